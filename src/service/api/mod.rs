//! The wire: what the API answers ([`views`]).

pub mod views;
