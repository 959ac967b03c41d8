//! Tells the tests which vector builds of the sweep this machine can run, so that a test of a
//! build the CPU lacks is reported as ignored instead of passing without having run:
//! `dem2d_cpu_avx2` and `dem2d_cpu_avx512` (F and VL) are set when the CPU building the crate
//! has them (tests run where they are built; a test run on another CPU still checks at run time
//! and fails if its build is missing). The library itself does not use them: it picks its
//! kernels at run time.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(dem2d_cpu_avx2)");
    println!("cargo::rustc-check-cfg=cfg(dem2d_cpu_avx512)");
    println!("cargo::rerun-if-changed=build.rs");
    #[cfg(target_arch = "x86_64")]
    {
        let target = std::env::var("TARGET").unwrap_or_default();
        let host = std::env::var("HOST").unwrap_or_default();
        if target == host {
            if std::arch::is_x86_feature_detected!("avx2") {
                println!("cargo::rustc-cfg=dem2d_cpu_avx2");
            }
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
            {
                println!("cargo::rustc-cfg=dem2d_cpu_avx512");
            }
        }
    }
}
