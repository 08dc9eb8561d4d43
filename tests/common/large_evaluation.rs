//! A finished evaluation of many rockets, written into a database through the store as a worker
//! would commit it: its impacts are made up (a fixed-increment sequence spread like a Monte
//! Carlo's, no random numbers needed) and its statistics computed from them. Flying 100 000
//! rockets would take two minutes on two cores and has nothing to do with how the answer is
//! served. Shared by `tests/api/large_results.rs` and `benches/answer_reads.rs`.

use std::path::Path;

use tolplan::dispersion::{EvaluationResult, dispersion};
use tolplan::planning::commands::Evaluate;
use tolplan::planning::records::StoredRequest;
use tolplan::quality::{Quality, QualityMix};
use tolplan::store::Store;
use tolplan::store::batches::Committed;
use tolplan::store::evaluations::{ImpactRow, NewEvaluation};

/// Impacts committed at a time: 20 commits for 100 000 rockets instead of 2000.
const FIXTURE_BATCH_SAMPLES: u64 = 5000;

/// Stores a done evaluation of `samples` rockets in `db` (created when missing); its id.
pub async fn store(db: &Path, samples: usize) -> i64 {
    let store = Store::open(db).await.unwrap().with_batch_samples(FIXTURE_BATCH_SAMPLES);
    let mix = QualityMix::uniform(&tolplan::rocket::reference_design().characteristics, Quality::Low);
    let body = Evaluate::plain(None, Default::default(), mix, samples as u64, 1);
    let request = StoredRequest::new(&body, tolplan::rocket::reference_design()).unwrap();
    let text = serde_json::to_string(&request).unwrap();
    let key = request.key();
    let submitted = store
        .submit_evaluation(NewEvaluation { key: &key, request_json: &text, samples: samples as i64, batch_samples: None }, 10)
        .await
        .unwrap()
        .unwrap();
    let evaluation = submitted.evaluation_id();
    let impacts: Vec<ImpactRow> = (0..samples)
        .map(|i| {
            let (a, b) = ((i as f64 * 0.618_033_988_75).fract(), (i as f64 * 0.414_213_562_37).fract());
            ImpactRow { sample: i as i64, range_m: 13_700.0 + 240.0 * (a - 0.5), drift_m: 15.0 + 130.0 * (b - 0.5), time_s: 48.0 + a }
        })
        .collect();
    let mix = body.mix.clone();
    let finish = move |all: Vec<ImpactRow>| {
        let range: Vec<f64> = all.iter().map(|i| i.range_m).collect();
        let drift: Vec<f64> = all.iter().map(|i| i.drift_m).collect();
        let result = EvaluationResult {
            mix,
            samples: samples as u64,
            seed: 1,
            qe_deg: 20.0,
            ideal: tolplan::flight::Impact { range_m: 13_700.0, drift_m: 15.0, time_s: 48.0, speed_m_s: 300.0 },
            dispersion: dispersion(&range, &drift).unwrap(),
            characteristics: vec![],
            controlled: None,
            controlled_statistics: Vec::new(),
        };
        Ok(serde_json::to_string(&result).unwrap())
    };
    let mut last = None;
    while let Some(batch) = store.claim_batch("fixture", 0.0, f64::MAX).await.unwrap() {
        let chunk = &impacts[batch.first_sample as usize..batch.end_sample as usize];
        last = Some(store.commit_batch(&batch, "fixture", chunk, finish.clone()).await.unwrap());
    }
    assert_eq!(last, Some(Committed::Finished));
    store.pool.close().await;
    evaluation
}
