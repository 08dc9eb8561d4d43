//! Dormand–Prince 8(5,3) — Hairer's DOP853 (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.10) —
//! with its seventh-order continuous extension.
//!
//! The coefficients are those of Hairer's `dop853.f`, as tabulated in SciPy's
//! `scipy/integrate/_ivp/dop853_coefficients.py`; a test checks that every row of the tableau sums
//! to its node and that the weights sum to one. The flight uses it by default: on the rocket's
//! body-frame state it needed far fewer right-hand-side evaluations than DOPRI5, and in the
//! non-rolling coordinates the two cost about the same for the same impact error (README, Speed).

use super::State;
use super::adaptive::{Dense, EmbeddedPair, Step};

const C: [f64; 16] = [
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
];
/// Rows of the tableau as (column, coefficient), zeros left out; row 12 holds the weights b.
const A: [&[(usize, f64)]; 16] = [
    &[],
    &[(0, 0.05260015195876773)],
    &[(0, 0.0197250569845379), (1, 0.0591751709536137)],
    &[(0, 0.02958758547680685), (2, 0.08876275643042054)],
    &[(0, 0.2413651341592667), (2, -0.8845494793282861), (3, 0.924834003261792)],
    &[(0, 0.037037037037037035), (3, 0.17082860872947386), (4, 0.12546768756682242)],
    &[(0, 0.037109375), (3, 0.17025221101954405), (4, 0.06021653898045596), (5, -0.017578125)],
    &[(0, 0.03709200011850479), (3, 0.17038392571223998), (4, 0.10726203044637328), (5, -0.015319437748624402), (6, 0.008273789163814023)],
    &[
        (0, 0.6241109587160757),
        (3, -3.3608926294469414),
        (4, -0.868219346841726),
        (5, 27.59209969944671),
        (6, 20.154067550477894),
        (7, -43.48988418106996),
    ],
    &[
        (0, 0.47766253643826434),
        (3, -2.4881146199716677),
        (4, -0.590290826836843),
        (5, 21.230051448181193),
        (6, 15.279233632882423),
        (7, -33.28821096898486),
        (8, -0.020331201708508627),
    ],
    &[
        (0, -0.9371424300859873),
        (3, 5.186372428844064),
        (4, 1.0914373489967295),
        (5, -8.149787010746927),
        (6, -18.52006565999696),
        (7, 22.739487099350505),
        (8, 2.4936055526796523),
        (9, -3.0467644718982196),
    ],
    &[
        (0, 2.273310147516538),
        (3, -10.53449546673725),
        (4, -2.0008720582248625),
        (5, -17.9589318631188),
        (6, 27.94888452941996),
        (7, -2.8589982771350235),
        (8, -8.87285693353063),
        (9, 12.360567175794303),
        (10, 0.6433927460157636),
    ],
    &[
        (0, 0.054293734116568765),
        (5, 4.450312892752409),
        (6, 1.8915178993145003),
        (7, -5.801203960010585),
        (8, 0.3111643669578199),
        (9, -0.1521609496625161),
        (10, 0.20136540080403034),
        (11, 0.04471061572777259),
    ],
    &[
        (0, 0.056167502283047954),
        (6, 0.25350021021662483),
        (7, -0.2462390374708025),
        (8, -0.12419142326381637),
        (9, 0.15329179827876568),
        (10, 0.00820105229563469),
        (11, 0.007567897660545699),
        (12, -0.008298),
    ],
    &[
        (0, 0.03183464816350214),
        (5, 0.028300909672366776),
        (6, 0.053541988307438566),
        (7, -0.05492374857139099),
        (10, -0.00010834732869724932),
        (11, 0.0003825710908356584),
        (12, -0.00034046500868740456),
        (13, 0.1413124436746325),
    ],
    &[
        (0, -0.42889630158379194),
        (5, -4.697621415361164),
        (6, 7.683421196062599),
        (7, 4.06898981839711),
        (8, 0.3567271874552811),
        (12, -0.0013990241651590145),
        (13, 2.9475147891527724),
        (14, -9.15095847217987),
    ],
];
const E3: [(usize, f64); 8] = [
    (0, -0.18980075407240762),
    (5, 4.450312892752409),
    (6, 1.8915178993145003),
    (7, -5.801203960010585),
    (8, -0.4226823213237919),
    (9, -0.1521609496625161),
    (10, 0.20136540080403034),
    (11, 0.02265179219836082),
];
const E5: [(usize, f64); 8] = [
    (0, 0.01312004499419488),
    (5, -1.2251564463762044),
    (6, -0.4957589496572502),
    (7, 1.6643771824549864),
    (8, -0.35032884874997366),
    (9, 0.3341791187130175),
    (10, 0.08192320648511571),
    (11, -0.022355307863886294),
];
const D: [&[(usize, f64)]; 4] = [
    &[
        (0, -8.428938276109013),
        (5, 0.5667149535193777),
        (6, -3.0689499459498917),
        (7, 2.38466765651207),
        (8, 2.117034582445028),
        (9, -0.871391583777973),
        (10, 2.2404374302607883),
        (11, 0.6315787787694688),
        (12, -0.08899033645133331),
        (13, 18.148505520854727),
        (14, -9.194632392478356),
        (15, -4.436036387594894),
    ],
    &[
        (0, 10.427508642579134),
        (5, 242.28349177525817),
        (6, 165.20045171727028),
        (7, -374.5467547226902),
        (8, -22.113666853125306),
        (9, 7.733432668472264),
        (10, -30.674084731089398),
        (11, -9.332130526430229),
        (12, 15.697238121770845),
        (13, -31.139403219565178),
        (14, -9.35292435884448),
        (15, 35.81684148639408),
    ],
    &[
        (0, 19.985053242002433),
        (5, -387.0373087493518),
        (6, -189.17813819516758),
        (7, 527.8081592054236),
        (8, -11.57390253995963),
        (9, 6.8812326946963),
        (10, -1.0006050966910838),
        (11, 0.7777137798053443),
        (12, -2.778205752353508),
        (13, -60.19669523126412),
        (14, 84.32040550667716),
        (15, 11.99229113618279),
    ],
    &[
        (0, -25.69393346270375),
        (5, -154.18974869023643),
        (6, -231.5293791760455),
        (7, 357.6391179106141),
        (8, 93.40532418362432),
        (9, -37.45832313645163),
        (10, 104.0996495089623),
        (11, 29.8402934266605),
        (12, -43.53345659001114),
        (13, 96.32455395918828),
        (14, -39.17726167561544),
        (15, -149.72683625798564),
    ],
];

/// The DOP853 pair.
#[derive(Debug, Clone, Copy)]
pub struct Dop853;

/// Σ_j a_j k_j over a sparse row.
#[inline(always)]
fn combine<const N: usize>(row: &[(usize, f64)], k: &[State<N>]) -> State<N> {
    let mut acc = State::<N>::zeros();
    for &(j, a) in row {
        acc += k[j] * a;
    }
    acc
}

impl<const N: usize> EmbeddedPair<N> for Dop853 {
    const ERROR_EXPONENT: f64 = -1.0 / 8.0;
    const EVALUATIONS: usize = 12;
    const DENSE_EVALUATIONS: usize = 3;
    /// k_1 … k_12 and f(t + h, y_new).
    type Stages = [State<N>; 13];
    type Interpolant = Dense<N, 7>;

    #[inline]
    fn step(
        f: &impl Fn(f64, &State<N>) -> State<N>,
        t: f64,
        y: &State<N>,
        k1: &State<N>,
        h: f64,
        scale: &impl Fn(&State<N>, &State<N>) -> State<N>,
    ) -> Step<N, Self::Stages> {
        let mut k = [State::<N>::zeros(); 13];
        k[0] = *k1;
        for s in 1..12 {
            k[s] = f(t + C[s] * h, &(y + combine(A[s], &k[..s]) * h));
        }
        let y_new = y + combine(A[12], &k[..12]) * h;
        k[12] = f(t + h, &y_new);
        // Hairer's combined error estimate: the fifth-order estimate, damped by the third-order one
        // where that one is large (dop853.f, `err`/`err2`).
        let sc = scale(y, &y_new);
        let err5 = combine(&E5, &k).component_div(&sc).norm_squared();
        let err3 = combine(&E3, &k).component_div(&sc).norm_squared();
        let denominator = err5 + 0.01 * err3;
        let error = if denominator > 0.0 { h.abs() * err5 / (denominator * N as f64).sqrt() } else { 0.0 };
        Step { y_new, f_new: k[12], error, stages: k }
    }

    fn interpolant(
        f: &impl Fn(f64, &State<N>) -> State<N>,
        t: f64,
        h: f64,
        y: &State<N>,
        step: &Step<N, Self::Stages>,
    ) -> Self::Interpolant {
        let mut k = [State::<N>::zeros(); 16];
        k[..13].copy_from_slice(&step.stages);
        for s in 13..16 {
            k[s] = f(t + C[s] * h, &(y + combine(A[s], &k[..s]) * h));
        }
        let delta = step.y_new - y;
        let f_old = k[0];
        Dense {
            t0: t,
            h,
            y0: *y,
            f: [
                delta,
                f_old * h - delta,
                delta * 2.0 - (step.f_new + f_old) * h,
                combine(D[0], &k) * h,
                combine(D[1], &k) * h,
                combine(D[2], &k) * h,
                combine(D[3], &k) * h,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::adaptive::Interpolate;
    use super::super::{Adaptive, AdaptiveSettings, Stop};
    use super::*;
    use nalgebra::vector;

    #[test]
    fn tableau_is_consistent() {
        for s in 1..16 {
            let sum: f64 = A[s].iter().map(|&(_, a)| a).sum();
            assert!((sum - C[s]).abs() < 1e-14, "row {s}: {sum} vs {}", C[s]);
        }
        let b: f64 = A[12].iter().map(|&(_, a)| a).sum();
        assert!((b - 1.0).abs() < 1e-14);
        assert!(E5.iter().map(|&(_, e)| e).sum::<f64>().abs() < 1e-14);
        assert!(E3.iter().map(|&(_, e)| e).sum::<f64>().abs() < 1e-14);
    }

    fn oscillator(_t: f64, y: &State<2>) -> State<2> {
        vector![y[1], -y[0]]
    }

    #[test]
    fn converges_at_eighth_order_in_one_step() {
        // The local error of an eighth-order step is O(h⁹): halving h divides it by at least ~2⁹ =
        // 512 (on this linear problem by 2¹⁰, as the h⁹ term of its stability function vanishes).
        let scale = |_: &State<2>, _: &State<2>| vector![1.0, 1.0];
        let y0 = vector![1.0, 0.0];
        let err = |h: f64| {
            let step = <Dop853 as EmbeddedPair<2>>::step(&oscillator, 0.0, &y0, &oscillator(0.0, &y0), h, &scale);
            (step.y_new[0] - h.cos()).abs()
        };
        let ratio = err(0.4) / err(0.2);
        assert!(ratio > 450.0, "ratio {ratio}");
    }

    #[test]
    fn dense_output_is_accurate_inside_a_step() {
        let scale = |_: &State<2>, _: &State<2>| vector![1.0, 1.0];
        let y0 = vector![1.0, 0.0];
        let h = 0.3;
        let step = <Dop853 as EmbeddedPair<2>>::step(&oscillator, 0.0, &y0, &oscillator(0.0, &y0), h, &scale);
        let dense = <Dop853 as EmbeddedPair<2>>::interpolant(&oscillator, 0.0, h, &y0, &step);
        for th in [0.0, 0.25, 0.5, 0.9, 1.0] {
            let t = th * h;
            assert!((dense.at(t)[0] - t.cos()).abs() < 1e-9, "θ = {th}");
            assert!((dense.at(t)[1] + t.sin()).abs() < 1e-9, "θ = {th}");
        }
    }

    #[test]
    fn meets_tolerance_and_locates_events() {
        let s = Adaptive::<Dop853, 2>::new(AdaptiveSettings { rtol: 1e-10, atol: 1e-10, ..Default::default() }, vector![1.0, 1.0]);
        let t1 = 20.0 * std::f64::consts::PI;
        let seg = s.integrate(oscillator, 0.0, vector![1.0, 0.0], t1, |_, _| 1.0, |_, _| {}).unwrap();
        assert!((seg.y[0] - 1.0).abs() < 1e-8 && seg.y[1].abs() < 1e-8);
        // First zero of cos t at π/2, found on the dense output.
        let seg = s.integrate(oscillator, 0.0, vector![1.0, 0.0], 10.0, |_, y| y[0], |_, _| {}).unwrap();
        assert_eq!(seg.stop, Stop::Event(0));
        assert!((seg.t_s - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    }
}
