//! DOP853: the explicit Runge-Kutta pair of order 8 of Dormand & Prince with Hairer's 5th- and
//! 3rd-order error estimates, in granchain's adaptive engine ([`super::embedded`]).
//!
//! Prince & Dormand, "High order embedded Runge-Kutta formulae", J. Comput. Appl. Math. 7, 67
//! (1981); the DOP853 variant and its error combination `err5^2 / sqrt(err5^2 + 0.01 err3^2)`:
//! Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., Springer
//! 1993, sec. II.10 (code DOP853). Coefficients as printed there (30 significant digits,
//! as in Hairer's Fortran and in SciPy's `dop853_coefficients.py`). Twelve stages plus the
//! FSAL stage at the new point; the error estimates do not use it, so a rejected attempt
//! costs 11 evaluations and an accepted one 12. Controller as DOP853: clamps (1/3, 6) and
//! exponent 1/8 (the combined estimate behaves like h^8).

// The coefficients are kept with the 30 digits they are printed with (Hairer's Fortran).
#![allow(clippy::excessive_precision)]

use super::embedded::{Embedded, NystromPair, Options};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

const fn info(name: &'static str, summary: &'static str) -> MethodInfo {
    MethodInfo {
        name,
        summary,
        citation: "Prince & Dormand, J. Comput. Appl. Math. 7, 67 (1981); Hairer, Norsett & Wanner I (1993) II.10 (DOP853)",
        symplectic: false,
        time_reversible: false,
        implicit: false,
        step_control: StepControl::Adaptive,
        ..MethodInfo::DERIVED
    }
}

/// Registry entry of dop853.
pub const ENTRY: MethodEntry = MethodEntry {
    info: info(
        "dop853",
        "adaptive Dormand-Prince 8(5,3) (Hairer's DOP853), FSAL, granchain's own engine",
    ),
    make: |s: &Settings| Box::new(Embedded::new(ENTRY.registered(), pair(), s, Options::default())),
    scheme: Scheme::EmbeddedPair(pair),
};

/// Registry entry of dop853 landing on contact releases.
pub const RELEASE: MethodEntry = MethodEntry {
    info: info(
        "dop853-release",
        "dop853 whose steps end exactly on contact releases (located from the step's quintic)",
    ),
    make: |s: &Settings| {
        let o = Options {
            land_releases: true,
            ..Options::default()
        };
        Box::new(Embedded::new(RELEASE.registered(), pair(), s, o))
    },
    scheme: Scheme::EmbeddedPair(pair),
};

/// Rows of `A` for the 12 stages plus the FSAL row (= `b`).
#[rustfmt::skip]
pub fn a() -> Vec<Vec<f64>> {
    let mut a = vec![
        vec![],
        vec![5.26001519587677318785587544488e-2],
        vec![1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2],
        vec![2.95875854768068491816892993775e-2, 0.0, 8.87627564304205475450678981324e-2],
        vec![2.41365134159266685502369798665e-1, 0.0, -8.84549479328286085344864962717e-1,
             9.24834003261792003115737966543e-1],
        vec![3.7037037037037037037037037037e-2, 0.0, 0.0, 1.70828608729473871279604482173e-1,
             1.25467687566822425016691814123e-1],
        vec![3.7109375e-2, 0.0, 0.0, 1.70252211019544039314978060272e-1,
             6.02165389804559606850219397283e-2, -1.7578125e-2],
        vec![3.70920001185047927108779319836e-2, 0.0, 0.0, 1.70383925712239993810214054705e-1,
             1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2,
             8.27378916381402288758473766002e-3],
        vec![6.24110958716075717114429577812e-1, 0.0, 0.0, -3.36089262944694129406857109825,
             -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1,
             2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1],
        vec![4.77662536438264365890433908527e-1, 0.0, 0.0, -2.48811461997166764192642586468,
             -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1,
             1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1,
             -2.03312017085086261358222928593e-2],
        vec![-9.3714243008598732571704021658e-1, 0.0, 0.0, 5.18637242884406370830023853209,
             1.09143734899672957818500254654, -8.14978701074692612513997267357,
             -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1,
             2.49360555267965238987089396762, -3.0467644718982195003823669022],
        vec![2.27331014751653820792359768449, 0.0, 0.0, -1.05344954667372501984066689879e1,
             -2.00087205822486249909675718444, -1.79589318631187989172765950534e1,
             2.79488845294199600508499808837e1, -2.85899827713502369474065508674,
             -8.87285693353062954433549289258, 1.23605671757943030647266201528e1,
             6.43392746015763530355970484046e-1],
    ];
    a.push(b()[..12].to_vec());
    a
}

/// Eighth-order weights (13 entries, the FSAL stage has weight 0).
#[rustfmt::skip]
pub fn b() -> Vec<f64> {
    vec![5.42937341165687622380535766363e-2, 0.0, 0.0, 0.0, 0.0, 4.45031289275240888144113950566,
         1.89151789931450038304281599044, -5.8012039600105847814672114227,
         3.1116436695781989440891606237e-1, -1.52160949662516078556178806805e-1,
         2.01365400804030348374776537501e-1, 4.47106157277725905176885569043e-2, 0.0]
}

/// `b - bhat5`, the fifth-order error weights (Hairer's `ER`).
#[rustfmt::skip]
pub fn e5() -> Vec<f64> {
    vec![0.1312004499419488073250102996e-1, 0.0, 0.0, 0.0, 0.0,
         -0.1225156446376204440720569753e1, -0.4957589496572501915214079952,
         0.1664377182454986536961530415e1, -0.3503288487499736816886487290,
         0.3341791187130174790297318841, 0.8192320648511571246570742613e-1,
         -0.2235530786388629525884427845e-1, 0.0]
}

/// `b - bhat3`: bhat3 has weights 0.2440944881889763779527559055 (stage 1),
/// 0.7338466882816118573413617415 (stage 9) and 0.02205882352941176470588235294 (stage 12).
pub fn e3() -> Vec<f64> {
    let mut e = b();
    e[0] -= 0.244094488188976377952755905512;
    e[8] -= 0.733846688281611857341361741547;
    e[11] -= 0.220588235294117647058823529412e-1;
    e
}

/// Dormand-Prince 8(5,3) in Nyström form, with its second (3rd-order) error estimate.
pub fn pair() -> NystromPair {
    let (a, b) = (a(), b());
    let bhat5: Vec<f64> = b.iter().zip(e5()).map(|(b, e)| b - e).collect();
    let bhat3: Vec<f64> = b.iter().zip(e3()).map(|(b, e)| b - e).collect();
    let mut p = NystromPair::from_rk(&a, &b, &bhat5, 8, 7);
    let p3 = NystromPair::from_rk(&a, &b, &bhat3, 8, 3);
    p.e3 = Some((p3.ex, p3.ev));
    p.fac_min = 1.0 / 3.0;
    p.fac_max = 6.0;
    p
}
