//! A JSON body extractor that answers malformed bodies with [`ApiError`] and names the field
//! (its JSON path, from serde_path_to_error). Strict: the Content-Type is parsed as a media type
//! (`application/json` or a `+json` type, in any case, with parameters), and the body must be one
//! JSON value with nothing but white space after it.

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::header;
use serde::de::DeserializeOwned;

use super::error::ApiError;

pub struct ApiJson<T>(pub T);

/// Whether a Content-Type names JSON.
fn is_json(content_type: &str) -> bool {
    content_type
        .parse::<mime::Mime>()
        .is_ok_and(|m| m.type_() == mime::APPLICATION && (m.subtype() == mime::JSON || m.suffix().is_some_and(|s| s == mime::JSON)))
}

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for ApiJson<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, ApiError> {
        let content_type = req.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok());
        if !content_type.is_some_and(is_json) {
            return Err(ApiError::BadRequest { field: None, message: "the body must be JSON (Content-Type: application/json)".into() });
        }
        // Refuse a declared length over the limit before reading anything.
        let declared = req.headers().get(header::CONTENT_LENGTH).and_then(|v| v.to_str().ok()).and_then(|v| v.parse::<usize>().ok());
        if declared.is_some_and(|n| n > super::BODY_LIMIT_BYTES) {
            return Err(ApiError::PayloadTooLarge);
        }
        let bytes = Bytes::from_request(req, state).await.map_err(|e| {
            if e.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::PayloadTooLarge
            } else {
                ApiError::BadRequest { field: None, message: format!("cannot read the body: {e}") }
            }
        })?;
        let mut de = serde_json::Deserializer::from_slice(&bytes);
        let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let message = e.into_inner().to_string();
            if let Some(name) = crate::error::repeated_key(&message) {
                let field = if path == "." { name.to_string() } else { format!("{path}.{name}") };
                return ApiError::Invalid(crate::error::ValidationError::new(field, crate::error::GIVEN_TWICE));
            }
            let field = if path == "." { None } else { Some(path) };
            ApiError::BadRequest { field, message }
        })?;
        // One value only: `{...} trailing` or `{...}{...}` is refused, not half read.
        de.end().map_err(|e| ApiError::BadRequest { field: None, message: format!("the body must hold one JSON value: {e}") })?;
        Ok(ApiJson(value))
    }
}

#[cfg(test)]
mod tests {
    use super::is_json;

    #[test]
    fn content_types_are_parsed_as_media_types() {
        for ok in [
            "application/json",
            "APPLICATION/JSON",
            "application/json; charset=utf-8",
            "Application/Json;charset=UTF-8",
            "application/problem+json",
        ] {
            assert!(is_json(ok), "{ok}");
        }
        for bad in
            ["application/jsonx", "text/json", "application/x-www-form-urlencoded", "json", "", "application/", "application/json-seq"]
        {
            assert!(!is_json(bad), "{bad}");
        }
    }
}
