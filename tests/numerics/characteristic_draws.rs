//! Random numbers that stay put: each characteristic draws from a stream keyed by its name, so a
//! design with a fifth characteristic gives the first four exactly the draws they had, and the
//! paper's nine cases with the fifth perfect are the same rockets, impact for impact.

use std::sync::atomic::AtomicBool;

use serde_json::json;
use tolplan::dispersion::{ErrorDraw, EvaluationRequest, evaluate};
use tolplan::flight::{FlightOptions, Scenario};
use tolplan::paper::paper_cases;
use tolplan::quality::{Quality, QualityMix};
use tolplan::rocket::{Rocket, reference_design};

/// The reference design with a fin-cant characteristic added, first in the list, so that the
/// four's positions move too.
fn five() -> Rocket {
    let mut d = reference_design();
    let fin = serde_json::from_value(
        json!({ "name": "fin_alignment", "label": "fin cant", "kind": "fin_cant", "unit": "deg", "lsl": -0.2, "usl": 0.2 }),
    )
    .unwrap();
    d.characteristics.insert(0, fin);
    Rocket::new(d).unwrap()
}

#[test]
fn a_fifth_characteristic_leaves_the_first_fours_draws_as_they_were() {
    let (four, five) = (Rocket::reference(), five());
    let mix4 = QualityMix::uniform(&four.characteristics, Quality::Low);
    let mix5 = mix4.clone().with("fin_alignment", Quality::Standard);
    for seed in [1, 7] {
        let d4 = ErrorDraw::of(&four, &mix4, seed).unwrap();
        let d5 = ErrorDraw::of(&five, &mix5, seed).unwrap();
        for (k4, c) in four.characteristics.iter().enumerate() {
            let k5 = five.characteristic(&c.name).unwrap();
            assert_ne!(k4, k5, "the fifth moved the others' positions");
            for sample in [0, 1, 2, 999, 123_456] {
                assert_eq!(d4[k4].value(sample), d5[k5].value(sample), "{} sample {sample} seed {seed}", c.name);
            }
        }
        // And the fifth draws something of its own, not a copy of another stream.
        let fifth = d5[five.characteristic("fin_alignment").unwrap()].value(3).scalar();
        assert!(fifth != 0.0 && d4.iter().all(|d| d.value(3).vector().delta_rad.abs() != fifth.abs()));
    }
}

#[test]
fn the_nine_cases_with_the_fifth_perfect_are_the_same_rockets() {
    let (four, five) = (Rocket::reference(), five());
    let opts = FlightOptions::default();
    let cancel = AtomicBool::new(false);
    for case in paper_cases() {
        let run = |rocket: &Rocket, mix: QualityMix| {
            let req = EvaluationRequest { scenario: Scenario::default(), mix, samples: 24, seed: 3 };
            evaluate(rocket, &req, &opts, &|_| {}, &cancel).unwrap().impacts
        };
        let a = run(&four, case.mix.clone());
        let b = run(&five, case.mix.clone().with("fin_alignment", Quality::Perfect));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            // Bit for bit: the same errors give the same flight.
            let same = (x.sample, x.range_m.to_bits(), x.drift_m.to_bits(), x.time_s.to_bits())
                == (y.sample, y.range_m.to_bits(), y.drift_m.to_bits(), y.time_s.to_bits());
            assert!(same, "case {} sample {}: {x:?} vs {y:?}", case.case, x.sample);
            // The five-characteristic rocket has the fifth first, with no error.
            assert!(y.imperfections.errors[0].is_zero());
            assert_eq!(x.imperfections.errors[..], y.imperfections.errors[1..], "case {} sample {}", case.case, x.sample);
        }
    }
}
