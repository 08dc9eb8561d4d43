//! The answers of finished evaluations, which never change, kept in the forms that are costly to
//! make again: a small answer's JSON (a map lookup instead of a thousand-row query and a 100 kB
//! serialisation), and any answer's gzip, JSON or CSV (computed once: a 100 000-rocket answer took
//! 1.0 s gzipped against 0.29 s plain on every read, and twenty concurrent gzip CSV reads 24–35 s).
//!
//! Bounded in bytes, least recently used first out. A large answer's plain form is not kept: it is
//! streamed from the store page by page on every read (see `handlers::evaluations`), so that many
//! readers of one large result hold pages, not copies of it; its gzip is a third of its size or
//! less. However many readers ask for a form not kept yet, one makes it and the others wait for
//! it ([`AnswerCache::get_or_make`]).

use std::collections::HashMap;
use std::future::Future;
use std::sync::{Arc, Mutex};

use axum::body::Bytes;
use lru::LruCache;
use tokio::sync::OnceCell;

/// Bytes the cache may hold, by default: some ten 100 000-rocket answers gzipped as JSON and CSV
/// (3.1 and 2.8 MB), or hundreds of small ones.
pub const DEFAULT_BUDGET_BYTES: usize = 64 << 20;
/// Largest plain answer kept (about 10 000 rockets' impacts).
pub const MAX_ENTRY_BYTES: usize = 1 << 20;
/// Largest gzipped answer kept: over twice the largest there is (100 000 rockets, the most an
/// evaluation may have: 3.1 MB of JSON gzipped).
pub const MAX_CODED_ENTRY_BYTES: usize = 8 << 20;

/// Which form of a finished answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Form {
    Json,
    JsonGzip,
    CsvGzip,
}

impl Form {
    fn max_bytes(self) -> usize {
        match self {
            Form::Json => MAX_ENTRY_BYTES,
            Form::JsonGzip | Form::CsvGzip => MAX_CODED_ENTRY_BYTES,
        }
    }
}

type Key = (i64, Form);

/// A finished answer's bytes in one form, and the entity tag of its plain form (the coding's tag
/// is made from it on the way out, see `service::conditional`).
#[derive(Debug, Clone)]
pub struct Cached {
    pub body: Bytes,
    pub etag: String,
}

#[derive(Debug)]
pub struct AnswerCache {
    inner: Mutex<Inner>,
    /// The forms being made now, each with its readers waiting on it.
    making: Mutex<HashMap<Key, Arc<OnceCell<Cached>>>>,
}

#[derive(Debug)]
struct Inner {
    /// Unbounded in entries: the byte budget bounds it.
    entries: LruCache<Key, Cached>,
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
        Self { inner: Mutex::new(Inner { entries: LruCache::unbounded(), bytes: 0, budget_bytes }), making: Mutex::default() }
    }

    pub fn get(&self, id: i64, form: Form) -> Option<Cached> {
        self.inner.lock().ok()?.entries.get(&(id, form)).cloned()
    }

    /// Keeps `body` if it is small enough for its form, evicting the least recently used answers
    /// over budget.
    pub fn put(&self, id: i64, form: Form, body: Bytes, etag: String) {
        let Ok(mut inner) = self.inner.lock() else { return };
        if body.len() > form.max_bytes().min(inner.budget_bytes) {
            return;
        }
        inner.bytes += body.len();
        if let Some(old) = inner.entries.put((id, form), Cached { body, etag }) {
            inner.bytes -= old.body.len();
        }
        while inner.bytes > inner.budget_bytes {
            match inner.entries.pop_lru() {
                Some((_, evicted)) => inner.bytes -= evicted.body.len(),
                None => break,
            }
        }
    }

    /// The `form` of answer `id`: kept, or made by `make` and kept. However many ask at once, one
    /// `make` runs and the others wait for its result; if it fails or its reader goes away, the
    /// next one waiting runs its own.
    pub async fn get_or_make<E>(&self, id: i64, form: Form, make: impl Future<Output = Result<Cached, E>>) -> Result<Cached, E> {
        if let Some(kept) = self.get(id, form) {
            return Ok(kept);
        }
        let key = (id, form);
        let Ok(cell) = self.making.lock().map(|mut m| m.entry(key).or_default().clone()) else { return make.await };
        let _done = Making { cache: self, key, cell: &cell };
        let made = cell.get_or_try_init(|| make).await?.clone();
        self.put(id, form, made.body.clone(), made.etag.clone());
        Ok(made)
    }

    /// Forgets every form of an answer that is no longer final (its impacts were dropped).
    pub fn remove(&self, id: i64) {
        let Ok(mut inner) = self.inner.lock() else { return };
        for form in [Form::Json, Form::JsonGzip, Form::CsvGzip] {
            if let Some(old) = inner.entries.pop(&(id, form)) {
                inner.bytes -= old.body.len();
            }
        }
    }

    /// Bytes held now.
    pub fn bytes(&self) -> usize {
        self.inner.lock().map_or(0, |i| i.bytes)
    }

    /// Answers held now.
    pub fn len(&self) -> usize {
        self.inner.lock().map_or(0, |i| i.entries.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One reader of a form being made; when it leaves, the form leaves the making once it is made or
/// no other reader waits for it.
struct Making<'a> {
    cache: &'a AnswerCache,
    key: Key,
    cell: &'a Arc<OnceCell<Cached>>,
}

impl Drop for Making<'_> {
    fn drop(&mut self) {
        let Ok(mut making) = self.cache.making.lock() else { return };
        // The map's clone and this reader's: no one else waits.
        let last = Arc::strong_count(self.cell) <= 2;
        if making.get(&self.key).is_some_and(|c| Arc::ptr_eq(c, self.cell)) && (self.cell.initialized() || last) {
            making.remove(&self.key);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;

    #[test]
    fn the_budget_is_in_bytes_and_the_least_recently_used_goes_first() {
        let cache = AnswerCache::with_budget(1000);
        for id in 0..3 {
            cache.put(id, Form::Json, Bytes::from(vec![b'x'; 400]), String::new());
        }
        // 1200 bytes do not fit: the oldest went.
        assert_eq!((cache.len(), cache.bytes()), (2, 800));
        assert!(cache.get(0, Form::Json).is_none());
        // Reading 1 makes 2 the oldest.
        assert!(cache.get(1, Form::Json).is_some());
        cache.put(3, Form::Json, Bytes::from(vec![b'y'; 400]), String::new());
        assert!(cache.get(2, Form::Json).is_none() && cache.get(1, Form::Json).is_some() && cache.get(3, Form::Json).is_some());
        // An answer over the budget is not kept at all.
        cache.put(4, Form::JsonGzip, Bytes::from(vec![b'z'; 1001]), String::new());
        assert!(cache.get(4, Form::JsonGzip).is_none());
        assert_eq!(cache.bytes(), 800);
        // Putting the same id again replaces it, counting its bytes once; another form is another entry.
        cache.put(3, Form::Json, Bytes::from(vec![b'y'; 100]), String::new());
        assert_eq!(cache.bytes(), 500);
        cache.put(3, Form::CsvGzip, Bytes::from(vec![b'c'; 100]), String::new());
        assert_eq!((cache.len(), cache.bytes()), (3, 600));
    }

    /// An answer whose impacts the retention pass dropped is forgotten in every form, so that no
    /// read is answered with the impacts from memory; others stay.
    #[test]
    fn a_removed_answer_goes_in_every_form() {
        let cache = AnswerCache::default();
        for (id, form) in [(1, Form::Json), (1, Form::JsonGzip), (1, Form::CsvGzip), (2, Form::Json)] {
            cache.put(id, form, Bytes::from(vec![0u8; 10]), "t".into());
        }
        cache.remove(1);
        assert!([Form::Json, Form::JsonGzip, Form::CsvGzip].iter().all(|&f| cache.get(1, f).is_none()));
        assert_eq!((cache.len(), cache.bytes()), (1, 10));
        assert!(cache.get(2, Form::Json).is_some());
    }

    #[test]
    fn each_form_has_its_own_entry_limit() {
        let cache = AnswerCache::default();
        cache.put(1, Form::Json, Bytes::from(vec![b'x'; MAX_ENTRY_BYTES + 1]), String::new());
        cache.put(1, Form::JsonGzip, Bytes::from(vec![b'x'; MAX_ENTRY_BYTES + 1]), String::new());
        assert!(cache.get(1, Form::Json).is_none() && cache.get(1, Form::JsonGzip).is_some());
        cache.put(2, Form::CsvGzip, Bytes::from(vec![b'x'; MAX_CODED_ENTRY_BYTES + 1]), String::new());
        assert!(cache.get(2, Form::CsvGzip).is_none());
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn readers_at_once_make_a_form_once_and_a_failure_lets_the_next_try() {
        let cache = Arc::new(AnswerCache::default());
        let makes = Arc::new(AtomicUsize::new(0));
        let readers = (0..20).map(|_| {
            let (cache, makes) = (cache.clone(), makes.clone());
            tokio::spawn(async move {
                cache
                    .get_or_make(7, Form::CsvGzip, async {
                        makes.fetch_add(1, Ordering::SeqCst);
                        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
                        Ok::<_, ()>(Cached { body: Bytes::from_static(b"gz"), etag: "\"t\"".into() })
                    })
                    .await
                    .unwrap()
            })
        });
        for made in futures_util::future::join_all(readers).await {
            assert_eq!(made.unwrap().body, Bytes::from_static(b"gz"));
        }
        assert_eq!(makes.load(Ordering::SeqCst), 1);
        assert!(cache.get(7, Form::CsvGzip).is_some());
        assert!(cache.making.lock().unwrap().is_empty(), "nothing left being made");
        // A make that fails is not kept, and the next reader makes it again.
        assert!(cache.get_or_make(8, Form::JsonGzip, async { Err::<Cached, _>("store down") }).await.is_err());
        assert!(cache.get(8, Form::JsonGzip).is_none() && cache.making.lock().unwrap().is_empty());
        let made =
            cache.get_or_make(8, Form::JsonGzip, async { Ok::<_, ()>(Cached { body: Bytes::from_static(b"ok"), etag: String::new() }) });
        assert_eq!(made.await.unwrap().body, Bytes::from_static(b"ok"));
    }
}
