use tolplan::flight::*;
use tolplan::rocket::*;
fn main() {
    let r = Rocket::reference();
    let env = Environment::new(&Scenario::default()).unwrap();
    let opts = FlightOptions::default();
    let imp = Imperfections { nozzle: Misalignment::from_deg(0.046, 30.0), ..Default::default() };
    let mut s = 0.0;
    for _ in 0..300 {
        s += fly(&r, &imp, &env, 19f64.to_radians(), &opts).unwrap().impact.range_m;
    }
    println!("{s}");
}
