//! Contact models made of sub-models, chosen per pair of materials.
//!
//! A contact model is a composition of five sub-models, each a small pure function:
//! - normal ([`NormalModel`]): linear spring k_n δ (the paper's) or Hertz 4/3 E* √R* δ^{3/2};
//! - damping: β or ζ as the paper's dashpot, or a restitution e turned into ζ at set-up
//!   ([`restitution`]);
//! - tangential ([`TangentialModel`]): linear history spring k_s or Mindlin k_t = 8 G* a, both
//!   with the Coulomb limit and cohesion;
//! - rolling ([`RollingModel`]): none, constant torque (type A) or elastic–plastic
//!   spring–dashpot (type C, EPSD);
//! - adhesion ([`AdhesionModel`]): none (the constant cohesion of the sliding limit), DMT, JKR
//!   or a capillary liquid bridge.
//!
//! [`table`] resolves the choice and the coefficients of every pair of materials once, at
//! set-up; [`law`] applies them to one contact given its [`kinematics`], writing the contact's
//! history slots ([`ModelState`]). The uniform linear model never comes here: it stays on the
//! fused fast sweep (`crate::sweep`), and the general sweep (`crate::sweep_general`) serves
//! everything else.

pub mod kinematics;
pub mod law;
pub mod restitution;
pub mod table;

pub use kinematics::Kinematics;
pub use law::{model_law, ModelForce};
pub use table::{Interaction, MaterialModel, PairModel};

/// Number of history slots per contact (f64 each), the same for every model so that the store
/// is one flat array.
pub const HISTORY_SLOTS: usize = 4;
/// Slot of the Mindlin model: the contact radius a of the last step (m), for the rescaling of
/// the tangential spring on unloading.
pub const SLOT_RADIUS: usize = 0;
/// Slot of the EPSD rolling model: the rolling spring torque M_k on the first body (N·m).
pub const SLOT_ROLLING: usize = 1;
/// Slot of the JKR and capillary models: 1 while the contact or bridge holds, else 0.
pub const SLOT_BOND: usize = 2;
/// Spare slot, carried like the others (a new sub-model may take it).
pub const SLOT_SPARE: usize = 3;

/// History of one contact beyond the tangential spring (which stays in
/// [`crate::contact::store::ContactState`]), and its pure torque of the last step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ModelState {
    /// History slots ([`SLOT_RADIUS`], [`SLOT_ROLLING`], [`SLOT_BOND`], [`SLOT_SPARE`]); zero
    /// for a new contact. Carried whole by every rebuild and remap of the lists.
    pub slots: [f64; HISTORY_SLOTS],
    /// Pure (rolling) torque on the first body during the last step (N·m); the second body
    /// receives −torque. Apart from the torque of the tangential force (R·(F_s + D_s)). An
    /// output, not history: zero after a rebuild.
    pub torque: f64,
}

impl ModelState {
    /// The history carried to a rebuilt list: the slots, not the last torque.
    #[inline]
    pub fn history(&self) -> Self {
        Self {
            slots: self.slots,
            torque: 0.0,
        }
    }

    /// Whether every bit is zero (the history of a candidate apart).
    #[inline(always)]
    pub fn is_clear(&self) -> bool {
        let bits = |x: f64| x.to_bits();
        self.slots
            .iter()
            .fold(bits(self.torque), |a, &x| a | bits(x))
            == 0
    }

    /// The same contact's state seen with its two bodies in the other order (a renumbering
    /// that puts the second disc first): the rolling spring's torque on the first body
    /// changes sign (as ω_a − ω_b does); the contact radius and the bond are symmetric; the
    /// pure torque on the (new) first body is the old second's.
    #[inline]
    pub fn swapped(&self) -> Self {
        let mut s = *self;
        s.slots[SLOT_ROLLING] = -s.slots[SLOT_ROLLING];
        s.torque = -s.torque;
        s
    }
}

/// Normal sub-model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalModel {
    /// F_n = k_n δ (P10).
    #[default]
    Linear,
    /// F_n = 4/3 E* √R* δ^{3/2}, stiffness from the Young's moduli and Poisson ratios.
    Hertz,
}

/// Tangential sub-model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TangentialModel {
    /// ΔF_s = k_s v_s Δt (P9, P12), Coulomb limit with cohesion (P14).
    #[default]
    LinearHistory,
    /// ΔF_s = 8 G* a v_s Δt, the spring rescaled by a/a_old when the contact unloads.
    Mindlin,
}

/// Rolling-resistance sub-model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RollingModel {
    /// No rolling resistance.
    #[default]
    None,
    /// Type A: M = μ_r R* F_n against the relative rotation.
    ConstantTorque,
    /// Type C of Ai et al. (2011): rolling spring k_r, limit μ_r R* F_n, viscous part off at
    /// full mobilisation.
    Epsd,
}

/// Adhesion sub-model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AdhesionModel {
    /// Only the constant cohesion c of the sliding limit (P14).
    #[default]
    None,
    /// Derjaguin–Muller–Toporov: a constant pull 4πγR* while touching.
    Dmt,
    /// Johnson–Kendall–Roberts: the JKR force of the contact radius; the contact holds in
    /// tension down to the pull-off overlap.
    Jkr,
    /// A liquid bridge (Willett et al. 2000), formed at contact, ruptured at
    /// s_c = (1 + θ/2) V^{1/3} (Lian et al. 1993).
    Capillary,
}

/// The sub-models of one pair (or of all pairs). The default is the paper's linear law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ModelChoice {
    /// Normal sub-model.
    pub normal: NormalModel,
    /// Tangential sub-model.
    pub tangential: TangentialModel,
    /// Rolling sub-model.
    pub rolling: RollingModel,
    /// Adhesion sub-model.
    pub adhesion: AdhesionModel,
}

impl ModelChoice {
    /// Whether this is the paper's linear law (the fast sweep's).
    pub fn is_linear(&self) -> bool {
        *self == Self::default()
    }
}

impl NormalModel {
    /// Scenario names, in the order of the variants.
    pub const NAMES: [&'static str; 2] = ["linear", "hertz"];
    /// The model of a scenario name.
    pub fn from_name(s: &str) -> Option<Self> {
        [Self::Linear, Self::Hertz]
            .into_iter()
            .zip(Self::NAMES)
            .find_map(|(m, n)| (n == s).then_some(m))
    }
}

impl TangentialModel {
    /// Scenario names, in the order of the variants.
    pub const NAMES: [&'static str; 2] = ["linear_history", "mindlin"];
    /// The model of a scenario name.
    pub fn from_name(s: &str) -> Option<Self> {
        [Self::LinearHistory, Self::Mindlin]
            .into_iter()
            .zip(Self::NAMES)
            .find_map(|(m, n)| (n == s).then_some(m))
    }
}

impl RollingModel {
    /// Scenario names, in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["none", "constant_torque", "epsd"];
    /// The model of a scenario name.
    pub fn from_name(s: &str) -> Option<Self> {
        [Self::None, Self::ConstantTorque, Self::Epsd]
            .into_iter()
            .zip(Self::NAMES)
            .find_map(|(m, n)| (n == s).then_some(m))
    }
}

impl AdhesionModel {
    /// Scenario names, in the order of the variants.
    pub const NAMES: [&'static str; 4] = ["none", "dmt", "jkr", "capillary"];
    /// The model of a scenario name.
    pub fn from_name(s: &str) -> Option<Self> {
        [Self::None, Self::Dmt, Self::Jkr, Self::Capillary]
            .into_iter()
            .zip(Self::NAMES)
            .find_map(|(m, n)| (n == s).then_some(m))
    }
}
