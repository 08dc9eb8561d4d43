//! The wire, both ways: what clients post ([`requests`], converted into the planner's commands)
//! and what the API answers ([`views`]).

pub mod requests;
pub mod views;
