use tolplan::flight::*;
use tolplan::rocket::*;
fn main() {
    let r = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let o = FlightOptions::default();
    let qe = qe_for_range(&r, &env, 13700.0, &o).unwrap();
    let i0 = fly(&r, &Imperfections::none(), &env, qe, &o).unwrap().impact;
    for (n, imp) in [("H", Imperfections { warhead: Misalignment::from_deg(0.2, 30.0), ..Default::default() }),
        ("HC", Imperfections { warhead_chamber: Misalignment::from_deg(0.132, 30.0), ..Default::default() }),
        ("P", Imperfections { propellant: Misalignment::from_deg(0.132, 30.0), ..Default::default() }),
        ("N", Imperfections { nozzle: Misalignment::from_deg(0.046, 30.0), ..Default::default() })] {
        let i = fly(&r, &imp, &env, qe, &o).unwrap().impact;
        println!("{n}: dr {:.2} dd {:.2}", i.range_m - i0.range_m, i.drift_m - i0.drift_m);
    }
    for k in 0..8 { let imp = Imperfections { nozzle: Misalignment::from_deg(0.046, 45.0*k as f64), ..Default::default() };
        let i = fly(&r, &imp, &env, qe, &o).unwrap().impact; println!("phi {}: dr {:.2} dd {:.2}", 45*k, i.range_m - i0.range_m, i.drift_m - i0.drift_m); }
}
