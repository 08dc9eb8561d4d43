//! Impacts: a batch's impacts are one row of `impact_batches`, written by the batch's commit, and
//! read in sample order (whole, or a page at a time for a large result).
//!
//! Why one row per batch: at 100 worker machines the database's load was the impact rows, one
//! `INSERT` row of five values and a primary-key entry per rocket (the README's sizing). A batch's
//! impacts are written together, read together in sample order and dropped together, so they are
//! one row: the evaluation, the samples [first, end) and a blob of the impacts in sample order,
//! each three little-endian `f64`s (range, drift, time: [`IMPACT_BYTES`] bytes, the values as
//! they were flown, bit for bit). The sample index is the blob's position, so it is not stored.
//!
//! Impacts of before (migration 14), a row per rocket in `impacts`, are moved into this form when
//! `serve` or `tolplan migrate` opens the database ([`move_legacy_impacts`]); a process that only
//! opens an existing database refuses one that still holds some (`Store::open_existing`), so every
//! reader here sees every impact in one place.

use serde::Serialize;
use sqlx::{AnyConnection, Row};

use super::Store;

/// One stored impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImpactRow {
    pub sample: i64,
    pub range_m: f64,
    pub drift_m: f64,
    pub time_s: f64,
}

/// Bytes of one impact in a batch's blob: range, drift and time, little-endian `f64` each.
pub const IMPACT_BYTES: usize = 24;

/// The most impacts of before one batch row made of them holds ([`move_legacy_impacts`]).
const LEGACY_SAMPLES_PER_ROW: usize = 1000;
/// The most impacts of before one transaction of [`move_legacy_impacts`] moves (fewer in the
/// tests, so that theirs take more than one).
const LEGACY_SAMPLES_PER_TX: i64 = if cfg!(test) { 1500 } else { 50_000 };

/// The blob of `impacts` (in sample order): [`IMPACT_BYTES`] each.
pub fn encode(impacts: &[ImpactRow]) -> Vec<u8> {
    let mut out = Vec::with_capacity(impacts.len() * IMPACT_BYTES);
    for i in impacts {
        out.extend_from_slice(&i.range_m.to_le_bytes());
        out.extend_from_slice(&i.drift_m.to_le_bytes());
        out.extend_from_slice(&i.time_s.to_le_bytes());
    }
    out
}

/// The impacts of the blob of samples [first, end), those above `after` only, appended to `out`
/// while it holds fewer than `limit`. A blob whose length is not the samples' is an error naming
/// the row (the schema's CHECK rules it out; a damaged database is reported, not misread).
fn decode_into(out: &mut Vec<ImpactRow>, first: i64, end: i64, blob: &[u8], after: i64, limit: usize) -> Result<(), sqlx::Error> {
    let n = usize::try_from(end - first).unwrap_or(0);
    if blob.len() != n * IMPACT_BYTES {
        return Err(sqlx::Error::Decode(
            format!("the impacts of samples [{first}, {end}) are {} bytes, not {IMPACT_BYTES} per sample", blob.len()).into(),
        ));
    }
    let f64_at = |at: usize| f64::from_le_bytes(blob[at..at + 8].try_into().expect("8 bytes"));
    let skip = usize::try_from(after + 1 - first).unwrap_or(0).min(n);
    for k in skip..n {
        if out.len() >= limit {
            break;
        }
        let at = k * IMPACT_BYTES;
        out.push(ImpactRow { sample: first + k as i64, range_m: f64_at(at), drift_m: f64_at(at + 8), time_s: f64_at(at + 16) });
    }
    Ok(())
}

/// Decodes rows of `first_sample`, `end_sample`, `impacts` into `out` as [`decode_into`] does; the
/// end of the last row read.
fn decode_rows(out: &mut Vec<ImpactRow>, rows: &[sqlx::any::AnyRow], after: i64, limit: usize) -> Result<Option<i64>, sqlx::Error> {
    let mut last_end = None;
    for r in rows {
        let (first, end): (i64, i64) = (r.try_get("first_sample")?, r.try_get("end_sample")?);
        let blob: Vec<u8> = r.try_get("impacts")?;
        decode_into(out, first, end, &blob, after, limit)?;
        last_end = Some(end);
    }
    Ok(last_end)
}

/// Batch rows read at most per statement of a page ([`Store::impacts_after`]), so that a page of
/// small batches takes few round trips and one of large batches holds few blobs.
const MAX_ROWS_PER_READ: i64 = 256;

impl Store {
    /// Every stored impact of an evaluation, in sample order.
    pub async fn impacts(&self, evaluation: i64) -> Result<Vec<ImpactRow>, sqlx::Error> {
        let mut conn = self.pool.acquire().await?;
        impacts_on(&mut conn, evaluation).await
    }

    /// At most `limit` impacts of an evaluation with a sample index above `after`, in sample order:
    /// a page of a keyset scan, so that a large result can be streamed without holding a
    /// connection (or the whole result) for the length of the response. The page starts at the
    /// batch row holding the first sample above `after` (found through the primary key, never by
    /// scanning the rows before it), and reads as many rows as the page needs, guessed from the
    /// size of the first.
    pub async fn impacts_after(&self, evaluation: i64, after: i64, limit: i64) -> Result<Vec<ImpactRow>, sqlx::Error> {
        let limit = usize::try_from(limit.max(0)).unwrap_or(usize::MAX);
        let mut out = Vec::with_capacity(limit.min(100_000));
        let mut from = after;
        let mut rows_wanted: i64 = 1;
        while out.len() < limit {
            // The row holding sample `from + 1` (the last to start at or before it), or the first
            // after it, and those that follow; none ends at or before it.
            let rows = sqlx::query(
                "SELECT first_sample, end_sample, impacts FROM impact_batches
                 WHERE evaluation_id = $1 AND end_sample > $2 AND first_sample >= COALESCE(
                     (SELECT MAX(first_sample) FROM impact_batches WHERE evaluation_id = $1 AND first_sample <= $2), $2)
                 ORDER BY first_sample LIMIT $3",
            )
            .bind(evaluation)
            .bind(from.saturating_add(1))
            .bind(rows_wanted)
            .fetch_all(&self.pool)
            .await?;
            let before = out.len();
            let Some(end) = decode_rows(&mut out, &rows, from, limit)? else {
                break;
            };
            if (rows.len() as i64) < rows_wanted {
                break; // the evaluation's last row was read
            }
            from = end - 1;
            // The rows still wanted at the size of those just read.
            let per_row = ((out.len() - before) as f64 / rows.len() as f64).max(1.0);
            let left = limit.saturating_sub(out.len()) as f64;
            rows_wanted = ((left / per_row).ceil() as i64).clamp(1, MAX_ROWS_PER_READ);
        }
        Ok(out)
    }

    /// The rows an evaluation's impacts take in the store: one per committed batch (for tests and
    /// the benchmarks, which show that no row is written per rocket).
    pub async fn impact_rows(&self, evaluation: i64) -> Result<i64, sqlx::Error> {
        sqlx::query("SELECT COUNT(*) AS n FROM impact_batches WHERE evaluation_id = $1")
            .bind(evaluation)
            .fetch_one(&self.pool)
            .await?
            .try_get("n")
    }
}

/// Stores a batch's impacts on `conn` (inside its commit) as one row for samples [first, end):
/// `impacts` must be exactly those samples, in order (a worker's flight of the batch), which is
/// checked, so that a blob never says one sample where it holds another. An empty batch (the one
/// that only computes a result) stores nothing. A second commit of the same batch would meet the
/// primary key (evaluation, first sample); the lease check before it refuses it first.
pub(crate) async fn insert_impacts(
    conn: &mut AnyConnection,
    evaluation: i64,
    (first, end): (i64, i64),
    impacts: &[ImpactRow],
) -> Result<(), sqlx::Error> {
    let in_order = impacts.iter().enumerate().all(|(k, i)| i.sample == first + k as i64);
    if !in_order || impacts.len() as i64 != end - first {
        let got = match (impacts.first(), impacts.last()) {
            (Some(a), Some(b)) => format!("{} impacts, samples {} to {}", impacts.len(), a.sample, b.sample),
            _ => "no impacts".to_string(),
        };
        return Err(sqlx::Error::InvalidArgument(format!(
            "a batch of samples [{first}, {end}) commits each of its samples once, in order; got {got}"
        )));
    }
    if impacts.is_empty() {
        return Ok(());
    }
    sqlx::query("INSERT INTO impact_batches (evaluation_id, first_sample, end_sample, impacts) VALUES ($1, $2, $3, $4)")
        .bind(evaluation)
        .bind(first)
        .bind(end)
        .bind(encode(impacts))
        .execute(conn)
        .await?;
    Ok(())
}

/// Every impact of an evaluation, in sample order, read on `conn`.
pub(crate) async fn impacts_on(conn: &mut AnyConnection, evaluation: i64) -> Result<Vec<ImpactRow>, sqlx::Error> {
    let rows = sqlx::query("SELECT first_sample, end_sample, impacts FROM impact_batches WHERE evaluation_id = $1 ORDER BY first_sample")
        .bind(evaluation)
        .fetch_all(conn)
        .await?;
    let mut out = Vec::new();
    decode_rows(&mut out, &rows, -1, usize::MAX)?;
    Ok(out)
}

/// The sample ranges [first, end) an evaluation's stored impacts cover, in sample order (disjoint:
/// a batch is laid only over what is missing), read on `conn` without their blobs.
pub(crate) async fn stored_ranges_on(conn: &mut AnyConnection, evaluation: i64) -> Result<Vec<(i64, i64)>, sqlx::Error> {
    sqlx::query("SELECT first_sample, end_sample FROM impact_batches WHERE evaluation_id = $1 ORDER BY first_sample")
        .bind(evaluation)
        .fetch_all(conn)
        .await?
        .iter()
        .map(|r| Ok((r.try_get("first_sample")?, r.try_get("end_sample")?)))
        .collect()
}

/// SQL for the number of impacts stored for evaluation `$1`.
pub(crate) const STORED_COUNT_OF_1: &str =
    "(SELECT CAST(COALESCE(SUM(end_sample - first_sample), 0) AS BIGINT) FROM impact_batches WHERE evaluation_id = $1)";

/// Whether the database on `conn` still holds impacts of before migration 14 (a row per rocket in
/// `impacts`) that [`move_legacy_impacts`] has not moved.
pub(crate) async fn legacy_impacts_left(conn: &mut AnyConnection) -> Result<bool, sqlx::Error> {
    Ok(sqlx::query("SELECT 1 AS one FROM impacts LIMIT 1").fetch_optional(conn).await?.is_some())
}

/// Moves the impacts of before migration 14 (a row per rocket in `impacts`) into batch rows, each
/// run of consecutive samples cut into rows of at most [`LEGACY_SAMPLES_PER_ROW`]; the impacts
/// moved. Each part (at most [`LEGACY_SAMPLES_PER_TX`] impacts of one evaluation) is one write transaction that inserts the rows and deletes what it moved, so a
/// crash between two parts loses nothing and the next open goes on from there, and two processes
/// opening the database at once each move what the other has not. Run by [`Store::open`] after the
/// migrations (SQL alone cannot write a float's bytes on SQLite).
pub(crate) async fn move_legacy_impacts(store: &Store) -> Result<i64, sqlx::Error> {
    let mut moved = 0;
    loop {
        let mut tx = store.begin_write().await?;
        let Some(evaluation) = sqlx::query_scalar::<_, i64>("SELECT evaluation_id FROM impacts ORDER BY evaluation_id LIMIT 1")
            .fetch_optional(&mut *tx)
            .await?
        else {
            return Ok(moved);
        };
        let rows: Vec<ImpactRow> =
            sqlx::query("SELECT sample, range_m, drift_m, time_s FROM impacts WHERE evaluation_id = $1 ORDER BY sample LIMIT $2")
                .bind(evaluation)
                .bind(LEGACY_SAMPLES_PER_TX)
                .fetch_all(&mut *tx)
                .await?
                .iter()
                .map(|r| {
                    Ok(ImpactRow {
                        sample: r.try_get("sample")?,
                        range_m: r.try_get("range_m")?,
                        drift_m: r.try_get("drift_m")?,
                        time_s: r.try_get("time_s")?,
                    })
                })
                .collect::<Result<_, sqlx::Error>>()?;
        for run in runs(&rows) {
            for part in run.chunks(LEGACY_SAMPLES_PER_ROW) {
                let span = (part[0].sample, part[part.len() - 1].sample + 1);
                insert_impacts(&mut tx, evaluation, span, part).await?;
            }
        }
        let (low, high) = (rows[0].sample, rows[rows.len() - 1].sample);
        sqlx::query("DELETE FROM impacts WHERE evaluation_id = $1 AND sample >= $2 AND sample <= $3")
            .bind(evaluation)
            .bind(low)
            .bind(high)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        moved += rows.len() as i64;
    }
}

/// `rows` (in sample order) cut into runs of consecutive samples.
fn runs(rows: &[ImpactRow]) -> Vec<&[ImpactRow]> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..=rows.len() {
        if k == rows.len() || rows[k].sample != rows[k - 1].sample + 1 {
            out.push(&rows[start..k]);
            start = k;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(sample: i64, x: f64) -> ImpactRow {
        ImpactRow { sample, range_m: 13_700.0 + x, drift_m: -x / 3.0, time_s: 48.0 + x * 1e-9 }
    }

    /// The blob gives back every value bit for bit, signed zeros, subnormals, infinities and NaNs
    /// included, and its samples from the row's first.
    #[test]
    fn a_blob_keeps_every_bit() {
        let specials = [0.0, -0.0, f64::MIN_POSITIVE / 3.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e308, -1.0 / 3.0];
        let rows: Vec<ImpactRow> = specials
            .iter()
            .enumerate()
            .map(|(k, &x)| ImpactRow { sample: 40 + k as i64, range_m: x, drift_m: -x, time_s: x * 0.5 })
            .collect();
        let blob = encode(&rows);
        assert_eq!(blob.len(), rows.len() * IMPACT_BYTES);
        let mut back = Vec::new();
        decode_into(&mut back, 40, 40 + rows.len() as i64, &blob, -1, usize::MAX).unwrap();
        let bits = |r: &ImpactRow| (r.sample, r.range_m.to_bits(), r.drift_m.to_bits(), r.time_s.to_bits());
        assert_eq!(back.iter().map(bits).collect::<Vec<_>>(), rows.iter().map(bits).collect::<Vec<_>>());
        // Above sample 43, at most 2.
        let mut page = Vec::new();
        decode_into(&mut page, 40, 48, &blob, 43, 2).unwrap();
        assert_eq!(page.iter().map(|r| r.sample).collect::<Vec<_>>(), [44, 45]);
        // A blob one byte short is an error naming its samples.
        let e = decode_into(&mut Vec::new(), 40, 48, &blob[1..], -1, usize::MAX).unwrap_err().to_string();
        assert!(e.contains("[40, 48)") && e.contains("191 bytes"), "{e}");
    }

    #[test]
    fn runs_are_cut_where_a_sample_is_missing() {
        let rows: Vec<ImpactRow> = [0, 1, 2, 5, 6, 9].iter().map(|&s| row(s, 0.0)).collect();
        let cut: Vec<Vec<i64>> = runs(&rows).iter().map(|r| r.iter().map(|i| i.sample).collect()).collect();
        assert_eq!(cut, [vec![0, 1, 2], vec![5, 6], vec![9]]);
        assert!(runs(&[]).is_empty());
    }

    /// Pages of every size over batches of uneven sizes give the whole set once, in order, and a
    /// page may start inside a batch; a commit of samples that are not its batch's is refused.
    #[tokio::test]
    async fn pages_read_across_and_inside_batch_rows() {
        let store = crate::store::test_store("impacts", "pages").await;
        sqlx::query("INSERT INTO evaluations (id, request_key, request_json, samples) VALUES (1, 'k', '{}', 100)")
            .execute(&store.pool)
            .await
            .unwrap();
        let all: Vec<ImpactRow> = (0..100).map(|i| row(i, i as f64 / 7.0)).collect();
        let mut conn = store.pool.acquire().await.unwrap();
        // Rows of 1, 7, 30, 2 and 60 samples.
        for (a, b) in [(0, 1), (1, 8), (8, 38), (38, 40), (40, 100)] {
            insert_impacts(&mut conn, 1, (a, b), &all[a as usize..b as usize]).await.unwrap();
        }
        let refused = insert_impacts(&mut conn, 1, (0, 3), &all[1..4]).await.unwrap_err().to_string();
        assert!(refused.contains("[0, 3)") && refused.contains("samples 1 to 3"), "{refused}");
        drop(conn);
        assert_eq!(store.impacts(1).await.unwrap(), all);
        assert_eq!(store.impact_rows(1).await.unwrap(), 5);
        for limit in [1, 2, 3, 7, 29, 31, 100, 1000] {
            let mut read = Vec::new();
            let mut after = -1;
            loop {
                let page = store.impacts_after(1, after, limit).await.unwrap();
                assert!(page.len() as i64 <= limit);
                read.extend_from_slice(&page);
                if (page.len() as i64) < limit {
                    break;
                }
                after = page.last().unwrap().sample;
            }
            assert_eq!(read, all, "pages of {limit}");
        }
        assert_eq!(store.impacts_after(1, 38, 3).await.unwrap(), all[39..42]);
        assert!(store.impacts_after(1, 99, 10).await.unwrap().is_empty());
        assert!(store.impacts_after(2, -1, 10).await.unwrap().is_empty());
    }

    /// A store of before migration 14: the migrations up to 13 on a fresh database, with the
    /// impacts of before written as that version wrote them (a row per rocket), unmoved.
    async fn store_of_before(db: &std::path::Path) -> Store {
        let options = crate::store::DbOptions::default();
        let store = match db.to_str().filter(|s| crate::store::is_postgres_url(s)) {
            Some(url) => Store::open_postgres(url, true, &options).await.unwrap(),
            None => Store::open_sqlite(db, true, &options).await.unwrap(),
        };
        let mut before = crate::store::migrator(store.backend);
        before.migrations = std::borrow::Cow::Owned(before.migrations.iter().filter(|m| m.version <= 13).cloned().collect());
        before.run(&store.pool).await.unwrap();
        store
    }

    /// Writes `rows` of evaluation `e` as the store of before did.
    async fn write_as_before(store: &Store, e: i64, rows: &[ImpactRow]) {
        for r in rows {
            sqlx::query("INSERT INTO impacts (evaluation_id, sample, range_m, drift_m, time_s) VALUES ($1, $2, $3, $4, $5)")
                .bind(e)
                .bind(r.sample)
                .bind(r.range_m)
                .bind(r.drift_m)
                .bind(r.time_s)
                .execute(&store.pool)
                .await
                .unwrap();
        }
    }

    /// The impacts of `e` as the store of before read them (its query, on its table).
    async fn read_as_before(store: &Store, e: i64) -> Vec<ImpactRow> {
        sqlx::query("SELECT sample, range_m, drift_m, time_s FROM impacts WHERE evaluation_id = $1 ORDER BY sample")
            .bind(e)
            .fetch_all(&store.pool)
            .await
            .unwrap()
            .iter()
            .map(|r| ImpactRow {
                sample: r.try_get("sample").unwrap(),
                range_m: r.try_get("range_m").unwrap(),
                drift_m: r.try_get("drift_m").unwrap(),
                time_s: r.try_get("time_s").unwrap(),
            })
            .collect()
    }

    /// An upgraded database loses nothing: a database of migration 13 holding a finished
    /// evaluation's 2600 impacts and a cancelled one's 55 (with a gap), a row per rocket, is refused
    /// by a worker's open until `serve` (`Store::open`) has moved them; then every impact reads back
    /// bit for bit as the store of before read it, in rows of at most 1000 consecutive samples
    /// (the finished one's in 4 rows over 2 transactions, the other's 2 runs in 2 rows), none is
    /// left in the old table, which refuses new rows, the jobs' progress counts the same, and a
    /// resubmission of the cancelled one flies exactly its gap and its tail.
    #[tokio::test]
    async fn an_upgraded_database_loses_no_impact() {
        let db = crate::store::test_db("impacts", "upgrade");
        let old = store_of_before(&db).await;
        for (id, key, samples) in [(1, "done", 2600), (2, "cancelled", 100)] {
            sqlx::query("INSERT INTO evaluations (id, request_key, request_json, samples, result_json) VALUES ($1, $2, '{}', $3, $4)")
                .bind(id as i64)
                .bind(key)
                .bind(samples as i64)
                .bind((id == 1).then_some("{\"n\": 2600}"))
                .execute(&old.pool)
                .await
                .unwrap();
        }
        let done: Vec<ImpactRow> = (0..2600).map(|i| row(i, (i as f64).sqrt() * 1e-3 - 0.7)).collect();
        let cancelled: Vec<ImpactRow> = (0..20).chain(40..75).map(|i| row(i, -(i as f64) / 11.0)).collect();
        write_as_before(&old, 1, &done).await;
        write_as_before(&old, 2, &cancelled).await;
        let expected = (read_as_before(&old, 1).await, read_as_before(&old, 2).await);
        assert_eq!((expected.0.len(), expected.1.len()), (2600, 55));
        // Migration 14 applied, the impacts not moved yet (a serve stopped before it moved them).
        crate::store::migrator(old.backend).run(&old.pool).await.unwrap();
        let options = crate::store::DbOptions::default();
        let refused = Store::open_existing(&db, &options).await.unwrap_err().to_string();
        assert!(refused.contains("lacks migration 14") && refused.contains("tolplan migrate"), "{refused}");

        let store = Store::open(&db).await.unwrap();
        let bits = |v: &[ImpactRow]| {
            v.iter().map(|r| (r.sample, r.range_m.to_bits(), r.drift_m.to_bits(), r.time_s.to_bits())).collect::<Vec<_>>()
        };
        assert_eq!(bits(&store.impacts(1).await.unwrap()), bits(&expected.0));
        assert_eq!(bits(&store.impacts(2).await.unwrap()), bits(&expected.1));
        let page = store.impacts_after(1, 1499, 1000).await.unwrap();
        assert_eq!(bits(&page), bits(&expected.0[1500..2500]));
        assert_eq!((store.impact_rows(1).await.unwrap(), store.impact_rows(2).await.unwrap()), (4, 2));
        let mut conn = store.pool.acquire().await.unwrap();
        assert_eq!(stored_ranges_on(&mut conn, 1).await.unwrap(), [(0, 1000), (1000, 1500), (1500, 2500), (2500, 2600)]);
        assert_eq!(stored_ranges_on(&mut conn, 2).await.unwrap(), [(0, 20), (40, 75)]);
        assert!(!legacy_impacts_left(&mut conn).await.unwrap());
        let insert = sqlx::query("INSERT INTO impacts (evaluation_id, sample, range_m, drift_m, time_s) VALUES (2, 90, 1, 2, 3)");
        let e = insert.execute(&mut *conn).await.unwrap_err().to_string();
        assert!(e.contains("since migration 14"), "{e}");
        drop(conn);
        Store::open_existing(&db, &options).await.expect("moved: a worker may open it");

        use crate::store::evaluations::{NewEvaluation, Submitted};
        let new = |key| NewEvaluation { key, request_json: "{}", samples: 100, batch_samples: None };
        let Some(Submitted::Pending { job, .. }) =
            store.clone().with_batch_samples(30).submit_evaluation(new("cancelled"), 10).await.unwrap()
        else {
            panic!("a cancelled evaluation is flown again")
        };
        assert_eq!(job.samples_done, 55);
        let mut spans = Vec::new();
        while let Some(b) = store.claim_batch("w", 0.0, 1e12).await.unwrap() {
            spans.push((b.first_sample, b.end_sample));
        }
        assert_eq!(spans, [(20, 40), (75, 100)]);
        assert!(matches!(store.submit_evaluation(new("done"), 10).await.unwrap(), Some(Submitted::Done { .. })));
    }
}
