//! The reader never panics and never allocates wildly, whatever the bytes: 10 000 random byte
//! strings (some behind a valid header) and 10 000 mutations of a valid file (half of them with
//! the length and checksum repaired, so that the body decoder itself sees the damage).
//!
//! A counting allocator measures, per thread, the peak of live heap bytes during each decode;
//! it must stay below a small multiple of the input's size (a corrupted length must be refused
//! before anything is allocated for it).

mod common;
use common::*;
use dem2d_checkpoint::*;
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::OnceLock;

struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn note(delta: isize) {
    let _ = LIVE.try_with(|l| {
        let now = l.get() + delta;
        l.set(now);
        let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size() as isize);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size as isize - layout.size() as isize);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Decodes `bytes`, returning whether it succeeded and the peak heap growth (bytes) during it.
fn decode_measured(bytes: &[u8]) -> (bool, isize) {
    let path = fake_path();
    let base = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(base));
    let result = decode_state(bytes, &path);
    let peak = PEAK.with(|p| p.get()) - base;
    let ok = match &result {
        Ok(_) => true,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            false
        }
    };
    drop(result);
    (ok, peak)
}

/// Heap a decode may use: the decoded state is at most about twice the size of its encoding.
fn allowed(len: usize) -> isize {
    (4 * len + 64 * 1024) as isize
}

fn valid() -> &'static [u8] {
    static V: OnceLock<Vec<u8>> = OnceLock::new();
    V.get_or_init(small_checkpoint)
}

fn fix_lengths_and_crc(b: &mut [u8]) {
    if b.len() < 32 || &b[..8] != MAGIC {
        return;
    }
    let n = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let at = 16 + n;
    if at + 8 + 4 > b.len() {
        return;
    }
    let body = (b.len() - at - 8 - 4) as u64;
    b[at..at + 8].copy_from_slice(&body.to_le_bytes());
    let end = b.len() - 4;
    let crc = crc32(&b[..end]);
    b[end..].copy_from_slice(&crc.to_le_bytes());
}

#[derive(Debug, Clone)]
enum Mutation {
    FlipBit(usize, u8),
    SetByte(usize, u8),
    /// Overwrites 8 bytes with a value: a length or count gone wrong.
    SetU64(usize, u64),
    Truncate(usize),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let big = prop_oneof![
        Just(u64::MAX),
        Just(1u64 << 32),
        Just(1u64 << 40),
        0u64..100_000,
        any::<u64>()
    ];
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(o, b)| Mutation::FlipBit(o, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(o, v)| Mutation::SetByte(o, v)),
        (any::<usize>(), big).prop_map(|(o, v)| Mutation::SetU64(o, v)),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..64))
            .prop_map(|(o, v)| Mutation::Insert(o, v)),
        (any::<usize>(), 1usize..256).prop_map(|(o, n)| Mutation::Delete(o, n)),
    ]
}

fn apply(b: &mut Vec<u8>, m: &Mutation) {
    let n = b.len();
    match *m {
        Mutation::FlipBit(o, bit) => b[o % n] ^= 1 << bit,
        Mutation::SetByte(o, v) => b[o % n] = v,
        Mutation::SetU64(o, v) => {
            let o = o % (n - 8);
            b[o..o + 8].copy_from_slice(&v.to_le_bytes());
        }
        Mutation::Truncate(o) => b.truncate(o % n),
        Mutation::Insert(o, ref v) => {
            let o = o % n;
            b.splice(o..o, v.iter().copied());
        }
        Mutation::Delete(o, k) => {
            let o = o % n;
            b.drain(o..(o + k).min(n));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(
        header in 0u8..3,
        tail in prop::collection::vec(any::<u8>(), 0..2048),
    ) {
        // 0: raw bytes; 1: behind the magic; 2: behind a whole valid header (the body decoder
        // is reached when the length and checksum are repaired).
        let mut b = Vec::new();
        if header >= 1 {
            b.extend_from_slice(MAGIC);
        }
        if header == 2 {
            b.extend_from_slice(&valid()[8..valid().len().min(64)]);
        }
        b.extend_from_slice(&tail);
        if header == 2 {
            b.extend_from_slice(&[0; 4]);
            fix_lengths_and_crc(&mut b);
        }
        let (_, peak) = decode_measured(&b);
        prop_assert!(peak <= allowed(b.len()), "{peak} bytes for an input of {}", b.len());
    }

    #[test]
    fn mutated_files_never_panic(
        mutations in prop::collection::vec(mutation(), 1..4),
        repair in any::<bool>(),
    ) {
        let mut b = valid().to_vec();
        for m in &mutations {
            if b.len() < 16 {
                break;
            }
            apply(&mut b, m);
        }
        if repair {
            fix_lengths_and_crc(&mut b);
        }
        let (ok, peak) = decode_measured(&b);
        prop_assert!(peak <= allowed(b.len()), "{peak} bytes for an input of {}", b.len());
        if !repair && b != valid() {
            // Unrepaired damage is always caught (by the header, the length or the CRC).
            prop_assert!(!ok, "a damaged file was accepted: {mutations:?}");
        }
        if ok {
            // Whatever decodes is either a world or a clear refusal, without a panic. The thread
            // count is set as `load_world` does (the stored one may be corrupted to billions).
            let mut s = decode_state(&b, &fake_path()).unwrap();
            s.params.threads = 1;
            let _ = dem2d_engine::World::from_state(s);
        }
    }
}

/// The bound is not vacuous: decoding the valid file uses about its size in heap.
#[test]
fn valid_file_decodes_within_the_bound() {
    let (ok, peak) = decode_measured(valid());
    assert!(ok);
    println!(
        "{} bytes decode with a peak of {peak} bytes of heap",
        valid().len()
    );
    assert!(peak > valid().len() as isize / 2 && peak <= allowed(valid().len()));
}
