//! Rigid groups: the parts of a head that no patch takes and that move as one body. Every hypoface head uses the
//! same numbering, so a pose's transforms ([`crate::RigidTransform`], group g ≥ 1 uses `rigid[g − 1]`) mean the same
//! thing on every mesh.

/// Vertices that stay where they are (or follow the net, when bound).
pub const STATIC_GROUP: u32 = 0;
/// The jaw: lower teeth and gums, the tongue; turned by open_jaw about the jaw hinge.
pub const JAW_GROUP: u32 = 1;
/// The left eyeball (the face's own left), turned about its centre.
pub const LEFT_EYE_GROUP: u32 = 2;
/// The right eyeball.
pub const RIGHT_EYE_GROUP: u32 = 3;
/// Parts fixed to the skull (upper teeth and gums, the mouth's roof): they turn with the head only.
pub const SKULL_GROUP: u32 = 4;
/// How many rigid transforms a pose carries (groups 1 to 4).
pub const RIGID_GROUP_COUNT: usize = 4;
