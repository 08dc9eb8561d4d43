use tolplan::flight::*;
use tolplan::rocket::*;
fn main() {
    let r = Rocket::reference();
    let m = r.ideal_at_ignition();
    println!(
        "mass {:.3} cg {:.4} Ix {:.5} Iy {:.3} Iz {:.3}",
        m.mass_kg,
        -m.cg_m.x,
        m.inertia_kg_m2[(0, 0)],
        m.inertia_kg_m2[(1, 1)],
        m.inertia_kg_m2[(2, 2)]
    );
    let g = &r.groups;
    println!(
        "warhead grp {:.2} expl {:.2} body {:.2} prop {:.2}",
        g.warhead.mass_kg + g.explosive.mass_kg,
        g.explosive.mass_kg,
        g.body.mass_kg,
        g.propellant.mass_kg
    );
    let b = r.assemble(&Imperfections::none());
    let s = b.mass_state(2.0);
    println!("burnout mass {:.2} cg {:.4} Ix {:.4} Iy {:.3}", s.mass_kg, -s.cg_m.x, s.inertia_kg_m2[(0, 0)], s.inertia_kg_m2[(1, 1)]);
    let env = Environment::new(&Scenario::default()).unwrap();
    let opts = FlightOptions::default();
    for qe in [15.0f64, 20.0, 45.0, 50.0] {
        let t0 = std::time::Instant::now();
        match fly(&r, &Imperfections::none(), &env, qe.to_radians(), &opts) {
            Ok(f) => println!(
                "qe {qe}: {:?} apex {:.1} vmax {:.1} exit {:?} work {:?} {:?}",
                f.impact,
                f.apex_m,
                f.max_speed_m_s,
                f.tube_exit,
                f.work,
                t0.elapsed()
            ),
            Err(e) => println!("qe {qe}: {e}"),
        }
    }
}
