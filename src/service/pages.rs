//! The list routes' paging: `?limit=` (1 to 100, default 50) and an opaque `?cursor=` taken from
//! the previous page's `next`, which is null on the last page. Unknown parameters are refused
//! with 400, naming the parameter.
//!
//! A cursor is the list's table and the last id seen (`jobs.154`), which the spec states as a
//! pattern per list so that every cursor it allows is one the server takes (before, it was the same
//! text base64url-encoded, and any other string the spec allowed was refused); a cursor of one
//! list is refused by another. Clients pass `next` back as it is.

use axum::extract::Query;
use axum::extract::rejection::QueryRejection;
use serde::Deserialize;

use super::error::ApiError;
use crate::planning::JobState;
use crate::planning::listing::{DEFAULT_PAGE, Listing, MAX_PAGE};

/// The query of a list route: paging, and the filters some lists have.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListQuery {
    limit: Option<String>,
    cursor: Option<String>,
    state: Option<String>,
    cost_table_id: Option<String>,
}

/// A list request, checked.
#[derive(Debug, Clone, Copy)]
pub struct PageRequest {
    pub listing: Listing,
    pub after: Option<i64>,
    pub limit: usize,
}

impl PageRequest {
    /// The job list's state filter (none on other lists).
    pub fn state(&self) -> Option<JobState> {
        match self.listing {
            Listing::Jobs { state } => state,
            _ => None,
        }
    }

    /// The optimisation list's cost-table filter (none on other lists).
    pub fn cost_table_id(&self) -> Option<i64> {
        match self.listing {
            Listing::Goals { cost_table_id } => cost_table_id,
            _ => None,
        }
    }
}

fn bad(field: &str, message: String) -> ApiError {
    ApiError::BadRequest { field: Some(field.into()), message: format!("{field}: {message}") }
}

pub fn cursor(listing: Listing, after: i64) -> String {
    format!("{}.{after}", listing.table())
}

fn decode_cursor(listing: Listing, text: &str) -> Result<i64, ApiError> {
    let refused = || bad("cursor", "not a cursor of this list; pass the `next` of the page before".into());
    let (list, id) = text.split_once('.').ok_or_else(refused)?;
    if list != listing.table() || id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        return Err(refused());
    }
    id.parse().map_err(|_| refused())
}

/// Parses a list query for `listing` (whose filters are those of its kind; a filter another list
/// has is refused here too).
pub fn page_request(query: Result<Query<ListQuery>, QueryRejection>, listing: Listing) -> Result<PageRequest, ApiError> {
    let Query(q) = query.map_err(|e| {
        let text = e.body_text();
        // serde's words: "unknown field `x`, expected one of ..."
        let field = text.split('`').nth(1).unwrap_or("query").to_string();
        ApiError::BadRequest { field: Some(field.clone()), message: format!("{field}: not a parameter of this list ({text})") }
    })?;
    let limit = match q.limit.as_deref() {
        None => DEFAULT_PAGE,
        Some(l) => match l.parse::<usize>() {
            Ok(n) if (1..=MAX_PAGE).contains(&n) => n,
            _ => return Err(bad("limit", format!("must be a whole number from 1 to {MAX_PAGE}, not `{l}`"))),
        },
    };
    let listing = match listing {
        Listing::Jobs { .. } => Listing::Jobs {
            state: q
                .state
                .as_deref()
                .map(|s| s.parse::<JobState>().map_err(|_| bad("state", "must be queued, running, done, failed or cancelled".into())))
                .transpose()?,
        },
        Listing::Goals { .. } => Listing::Goals {
            cost_table_id: q
                .cost_table_id
                .as_deref()
                .map(|s| s.parse::<i64>().map_err(|_| bad("cost_table_id", "must be a cost table's id (a whole number)".into())))
                .transpose()?,
        },
        other => other,
    };
    if q.state.is_some() && !matches!(listing, Listing::Jobs { .. }) {
        return Err(bad("state", "only the job list filters by state".into()));
    }
    if q.cost_table_id.is_some() && !matches!(listing, Listing::Goals { .. }) {
        return Err(bad("cost_table_id", "only the optimisation list filters by cost table".into()));
    }
    // An empty cursor is the first page, as an absent one is: a client that sends back the
    // `next` of the page before as `cursor=${next ?? ""}` starts over rather than failing.
    let after = q.cursor.as_deref().filter(|c| !c.is_empty()).map(|c| decode_cursor(listing, c)).transpose()?;
    Ok(PageRequest { listing, after, limit })
}

/// The `next` member of a page: the cursor of the following page, or null on the last.
pub fn next(listing: Listing, next_after: Option<i64>) -> Option<String> {
    next_after.map(|after| cursor(listing, after))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cursor_comes_back_to_its_id_on_its_own_list_only() {
        let jobs = Listing::Jobs { state: None };
        let c = cursor(jobs, 150);
        assert_eq!(decode_cursor(jobs, &c).unwrap(), 150);
        assert!(decode_cursor(Listing::Rockets, &c).is_err());
        for bad in ["", "!!", "jobs", "jobs.", "jobs.x", "jobs.-1", "jobs.+1", "am9iczoxNTQ", "jobs.99999999999999999999"] {
            assert!(decode_cursor(jobs, bad).is_err(), "{bad}");
        }
    }
}
