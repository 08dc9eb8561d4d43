use tolplan::flight::*;
use tolplan::rocket::*;
fn main() {
    let r = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let imp = Imperfections {
        nozzle: Misalignment::from_deg(0.046, 30.0),
        warhead_chamber: Misalignment::from_deg(0.13, 100.0),
        propellant: Misalignment::from_deg(0.13, 200.0),
        warhead: Misalignment::from_deg(0.2, 300.0),
    };
    for (rtol, atol) in [(1e-5, 1e-4), (1e-6, 1e-5), (1e-6, 1e-4), (1e-7, 1e-6), (1e-8, 1e-7), (1e-9, 1e-8), (1e-10, 1e-9), (1e-11, 1e-10)]
    {
        let opts = FlightOptions { rtol, atol, ..Default::default() };
        for im in [Imperfections::none(), imp] {
            let t0 = std::time::Instant::now();
            let f = fly(&r, &im, &env, 19f64.to_radians(), &opts).unwrap();
            println!(
                "rtol {rtol:e} atol {atol:e}: range {:.4} drift {:.4} t {:.4} steps {} rej {} {:?}",
                f.impact.range_m,
                f.impact.drift_m,
                f.impact.time_s,
                f.work.steps_accepted,
                f.work.steps_rejected,
                t0.elapsed()
            );
        }
    }
    let opts = FlightOptions { record_history: true, ..Default::default() };
    let f = fly(&r, &imp, &env, 19f64.to_radians(), &opts).unwrap();
    for p in f.history.iter().step_by(400) {
        println!(
            "t {:.2} v {:.1} p {:.1} q {:.4} r {:.4} a {:.4} b {:.4} M {:.2}",
            p.time_s, p.speed_m_s, p.p_rad_s, p.q_rad_s, p.r_rad_s, p.alpha_deg, p.beta_deg, p.mach
        );
    }
}
