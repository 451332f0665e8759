//! Cursor pagination: `page_size` and an opaque `page_token`, newest first.

use base64::Engine;
use base64::engine::general_purpose::URL_SAFE_NO_PAD;
use serde::Deserialize;
use utoipa::IntoParams;

use super::error::ApiError;

/// Items per page unless `page_size` says otherwise.
pub const DEFAULT_PAGE_SIZE: u32 = 20;
/// The largest `page_size`.
pub const MAX_PAGE_SIZE: u32 = 100;

/// The query parameters of a paginated list.
#[derive(Debug, Clone, Default, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct PageQuery {
    /// Items per page, 1 to 100 (default 20).
    #[param(minimum = 1, maximum = 100)]
    pub page_size: Option<u32>,
    /// The `next_page_token` of the previous page.
    pub page_token: Option<String>,
}

impl PageQuery {
    /// The page size and the cursor (`seq` below which items are listed).
    pub fn resolve(&self) -> Result<(u32, Option<i64>), ApiError> {
        let size = self.page_size.unwrap_or(DEFAULT_PAGE_SIZE);
        if !(1..=MAX_PAGE_SIZE).contains(&size) {
            return Err(ApiError::invalid("page_size", format!("must be in [1, {MAX_PAGE_SIZE}], got {size}")));
        }
        let cursor = match &self.page_token {
            None => None,
            Some(token) => {
                Some(decode(token).ok_or_else(|| ApiError::invalid("page_token", "is not a valid page token"))?)
            }
        };
        Ok((size, cursor))
    }
}

/// The token of the page after the item with this `seq`.
pub fn encode(seq: i64) -> String {
    URL_SAFE_NO_PAD.encode(format!("seq:{seq}"))
}

/// The `seq` inside a token.
fn decode(token: &str) -> Option<i64> {
    let bytes = URL_SAFE_NO_PAD.decode(token).ok()?;
    let text = std::str::from_utf8(&bytes).ok()?;
    text.strip_prefix("seq:")?.parse().ok()
}

/// Builds a page from `size + 1` fetched rows: the items and the next page's
/// token. The extra row only tells whether a next page exists.
pub fn page<R, T>(
    mut rows: Vec<R>,
    size: u32,
    seq: impl Fn(&R) -> i64,
    item: impl Fn(R) -> T,
) -> (Vec<T>, Option<String>) {
    let more = rows.len() > size as usize;
    rows.truncate(size as usize);
    let next_page_token = if more { rows.last().map(|r| encode(seq(r))) } else { None };
    (rows.into_iter().map(item).collect(), next_page_token)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_round_trip_and_junk_is_rejected() {
        assert_eq!(decode(&encode(42)), Some(42));
        assert_eq!(decode("!!"), None);
        assert_eq!(decode(&URL_SAFE_NO_PAD.encode("seq:x")), None);
    }
}
