//! Random fmi2 call sequences through the C ABI of the packed FMUs, checked call by call
//! against an independent model of what the standard and the argument checks demand
//! ([`shadow`]): [`calls`] describes a sequence, [`world`] runs it.
pub mod calls;
pub mod shadow;
pub mod world;
