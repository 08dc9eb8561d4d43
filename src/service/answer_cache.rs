//! The serialised answers of finished evaluations, which never change: reading one is then a map
//! lookup instead of a thousand-row query and a 100 kB serialisation.
//!
//! Bounded in bytes, least recently used first out. Only answers up to [`MAX_ENTRY_BYTES`] are kept:
//! a large result is streamed from the store page by page on every read (see
//! `handlers::evaluations`), so that many readers of one large result hold pages, not copies of it.

use std::sync::Mutex;

use axum::body::Bytes;
use lru::LruCache;

/// Bytes the cache may hold, by default.
pub const DEFAULT_BUDGET_BYTES: usize = 64 << 20;
/// Largest answer kept (about 10 000 rockets' impacts).
pub const MAX_ENTRY_BYTES: usize = 1 << 20;

/// A finished answer's bytes and its entity tag.
#[derive(Debug, Clone)]
pub struct Cached {
    pub body: Bytes,
    pub etag: String,
}

#[derive(Debug)]
pub struct AnswerCache {
    inner: Mutex<Inner>,
}

#[derive(Debug)]
struct Inner {
    /// Unbounded in entries: the byte budget bounds it.
    entries: LruCache<i64, Cached>,
    bytes: usize,
    budget_bytes: usize,
}

impl Default for AnswerCache {
    fn default() -> Self {
        Self::with_budget(DEFAULT_BUDGET_BYTES)
    }
}

impl AnswerCache {
    pub fn with_budget(budget_bytes: usize) -> Self {
        Self { inner: Mutex::new(Inner { entries: LruCache::unbounded(), bytes: 0, budget_bytes }) }
    }

    pub fn get(&self, id: i64) -> Option<Cached> {
        self.inner.lock().ok()?.entries.get(&id).cloned()
    }

    /// Keeps `body` if it is small enough, evicting the least recently used answers over budget.
    pub fn put(&self, id: i64, body: Bytes, etag: String) {
        if body.len() > MAX_ENTRY_BYTES.min(self.budget_bytes()) {
            return;
        }
        let Ok(mut inner) = self.inner.lock() else { return };
        inner.bytes += body.len();
        if let Some(old) = inner.entries.put(id, Cached { body, etag }) {
            inner.bytes -= old.body.len();
        }
        while inner.bytes > inner.budget_bytes {
            match inner.entries.pop_lru() {
                Some((_, evicted)) => inner.bytes -= evicted.body.len(),
                None => break,
            }
        }
    }

    /// Bytes held now.
    pub fn bytes(&self) -> usize {
        self.inner.lock().map_or(0, |i| i.bytes)
    }

    fn budget_bytes(&self) -> usize {
        self.inner.lock().map_or(0, |i| i.budget_bytes)
    }

    /// Answers held now.
    pub fn len(&self) -> usize {
        self.inner.lock().map_or(0, |i| i.entries.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_is_in_bytes_and_the_least_recently_used_goes_first() {
        let cache = AnswerCache::with_budget(1000);
        for id in 0..3 {
            cache.put(id, Bytes::from(vec![b'x'; 400]), String::new());
        }
        // 1200 bytes do not fit: the oldest went.
        assert_eq!((cache.len(), cache.bytes()), (2, 800));
        assert!(cache.get(0).is_none());
        // Reading 1 makes 2 the oldest.
        assert!(cache.get(1).is_some());
        cache.put(3, Bytes::from(vec![b'y'; 400]), String::new());
        assert!(cache.get(2).is_none() && cache.get(1).is_some() && cache.get(3).is_some());
        // An answer over the entry limit is not kept at all.
        cache.put(4, Bytes::from(vec![b'z'; 1001]), String::new());
        assert!(cache.get(4).is_none());
        assert_eq!(cache.bytes(), 800);
        // Putting the same id again replaces it, counting its bytes once.
        cache.put(3, Bytes::from(vec![b'y'; 100]), String::new());
        assert_eq!(cache.bytes(), 500);
    }
}
