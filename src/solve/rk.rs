//! Explicit Runge–Kutta integration with error control and dense output.
//!
//! Two embedded pairs of Dormand and Prince, as in Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I* (2nd ed., Springer 1993), §II.4–II.6 and their codes DOPRI5 and
//! DOP853:
//! - `dopri5`: 5(4), 7 stages with FSAL, PI step control, 4th-order continuous extension;
//! - `dop853`: 8(5,3), 12 stages, 7th-order continuous extension (3 more stages, computed
//!   only for steps that contain a sample time).
//!
//! Samples are taken at the requested times from the continuous extension, so the recorded
//! grid does not constrain the step size. A failed derivative (non-finite value, singular
//! mass matrix) rejects the step and retries with a quarter of the step; when the step falls
//! below round-off the run stops with the last fault.

// The coefficients are copied with all the digits Hairer publishes; rounding them by hand to
// f64 would only add a chance of a typo.
#![allow(clippy::excessive_precision)]

use super::dynamics::{Dynamics, Fault};
use super::StepControl;
use crate::kinds::Method;

/// Integration settings.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The embedded pair (`dopri5` or `dop853`).
    pub method: Method,
    /// Tolerances, end time and step limits.
    pub control: StepControl,
}

/// Counters of a run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Stats {
    pub steps: u64,
    pub rejected_steps: u64,
    pub function_evaluations: u64,
    /// The impacts at rigid stops and touch-downs, in time order.
    pub impacts: Vec<Impact>,
}

/// One impact: when, at which constraint row, and the impulse of that row.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Impact {
    /// Time of contact \[s\], located on the dense output.
    pub time: f64,
    /// The stop or contact (its element name).
    pub element: String,
    /// The row's impulse \[N·s for a contact or a slide's stop, N·m·s for a rotation's stop\].
    pub impulse: f64,
    /// The rate of the row's residual before and after \[m/s or rad/s\]: approach (> 0) and
    /// rebound (≤ 0).
    pub approach: f64,
    pub rebound: f64,
    /// The impulses Λ of the constraint rows held through the impact (loops, drives, held
    /// stops): (element, what the row holds, Λ) \[N·s for rows in m, N·m·s for rows in rad or
    /// 1\]; the generalized impulse of a row is +G_rowᵀ Λ (docs/physics.md).
    pub constraint_impulses: Vec<(String, String, f64)>,
}

/// Why integration stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// The derivative fails at the initial state.
    InitialFault(Fault),
    /// The step size fell below round-off at time `t`; `fault` is the last failed derivative.
    StepTooSmall {
        t: f64,
        h: f64,
        fault: Option<Fault>,
        y: Vec<f64>,
    },
    TooManySteps {
        t: f64,
        steps: u64,
    },
    /// The constraint rows came within [`SINGULAR_PIVOT_RATIO`] of dependent in the step
    /// from `t`: the smallest pivot ratio of G M⁻¹ Gᵀ and its row.
    Singular {
        t: f64,
        row: usize,
        ratio: f64,
    },
}

/// The smallest pivot ratio of G M⁻¹ Gᵀ (the independent part of a constraint row, squared,
/// relative to its largest in the run) an explicit step may meet. Passing a singular
/// configuration of the IFToMM N-four-bar (A02) at the tolerances of validation, the steps
/// that kept the assembly branch met ratios down to 1e-3 (a step straddling the singular
/// time), and the motion left its branch only after ratios below 1e-9 (multipliers of
/// 1/ratio times the loads): 1e-6 is a margin of a thousand on both sides.
pub const SINGULAR_PIVOT_RATIO: f64 = 1e-6;

// ---------------------------------------------------------------- DOPRI5 tableau
const D5_C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const D5_A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
const D5_E: [f64; 7] = [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
const D5_D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

// ---------------------------------------------------------------- DOP853 tableau
// Stages are numbered as in Hairer's DOP853: k1…k12 for the step, k14…k16 for the dense
// output (k13 = f(t + h, y_new) is the next step's k1). Row i of A holds a_{i,1..}.
const C853: [f64; 16] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510e+00,
    0.281649658092772603273242802490e+00,
    0.333333333333333333333333333333e+00,
    0.25e+00,
    0.307692307692307692307692307692e+00,
    0.651282051282051282051282051282e+00,
    0.6e+00,
    0.857142857142857142857142857142e+00,
    1.0,
    1.0,
    0.1e+00,
    0.2e+00,
    0.777777777777777777777777777778e+00,
];

const A853: [[f64; 12]; 12] = {
    let mut a = [[0.0; 12]; 12];
    a[1][0] = 5.26001519587677318785587544488e-2;
    a[2][0] = 1.97250569845378994544595329183e-2;
    a[2][1] = 5.91751709536136983633785987549e-2;
    a[3][0] = 2.95875854768068491816892993775e-2;
    a[3][2] = 8.87627564304205475450678981324e-2;
    a[4][0] = 2.41365134159266685502369798665e-1;
    a[4][2] = -8.84549479328286085344864962717e-1;
    a[4][3] = 9.24834003261792003115737966543e-1;
    a[5][0] = 3.7037037037037037037037037037e-2;
    a[5][3] = 1.70828608729473871279604482173e-1;
    a[5][4] = 1.25467687566822425016691814123e-1;
    a[6][0] = 3.7109375e-2;
    a[6][3] = 1.70252211019544039314978060272e-1;
    a[6][4] = 6.02165389804559606850219397283e-2;
    a[6][5] = -1.7578125e-2;
    a[7][0] = 3.70920001185047927108779319836e-2;
    a[7][3] = 1.70383925712239993810214054705e-1;
    a[7][4] = 1.07262030446373284651809199168e-1;
    a[7][5] = -1.53194377486244017527936158236e-2;
    a[7][6] = 8.27378916381402288758473766002e-3;
    a[8][0] = 6.24110958716075717114429577812e-1;
    a[8][3] = -3.36089262944694129406857109825e0;
    a[8][4] = -8.68219346841726006818189891453e-1;
    a[8][5] = 2.75920996994467083049415600797e1;
    a[8][6] = 2.01540675504778934086186788979e1;
    a[8][7] = -4.34898841810699588477366255144e1;
    a[9][0] = 4.77662536438264365890433908527e-1;
    a[9][3] = -2.48811461997166764192642586468e0;
    a[9][4] = -5.90290826836842996371446475743e-1;
    a[9][5] = 2.12300514481811942347288949897e1;
    a[9][6] = 1.52792336328824235832596922938e1;
    a[9][7] = -3.32882109689848629194453265587e1;
    a[9][8] = -2.03312017085086261358222928593e-2;
    a[10][0] = -9.3714243008598732571704021658e-1;
    a[10][3] = 5.18637242884406370830023853209e0;
    a[10][4] = 1.09143734899672957818500254654e0;
    a[10][5] = -8.14978701074692612513997267357e0;
    a[10][6] = -1.85200656599969598641566180701e1;
    a[10][7] = 2.27394870993505042818970056734e1;
    a[10][8] = 2.49360555267965238987089396762e0;
    a[10][9] = -3.0467644718982195003823669022e0;
    a[11][0] = 2.27331014751653820792359768449e0;
    a[11][3] = -1.05344954667372501984066689879e1;
    a[11][4] = -2.00087205822486249909675718444e0;
    a[11][5] = -1.79589318631187989172765950534e1;
    a[11][6] = 2.79488845294199600508499808837e1;
    a[11][7] = -2.85899827713502369474065508674e0;
    a[11][8] = -8.87285693353062954433549289258e0;
    a[11][9] = 1.23605671757943030647266201528e1;
    a[11][10] = 6.43392746015763530355970484046e-1;
    a
};

/// Weights b of the 8th-order solution (stages 1, 6–12; the others are zero).
const B853: [f64; 12] = [
    5.42937341165687622380535766363e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.45031289275240888144113950566e0,
    1.89151789931450038304281599044e0,
    -5.8012039600105847814672114227e0,
    3.1116436695781989440891606237e-1,
    -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1,
    4.47106157277725905176885569043e-2,
];
const BHH1: f64 = 0.244094488188976377952755905512e+00;
const BHH2: f64 = 0.733846688281611857341361741547e+00;
const BHH3: f64 = 0.220588235294117647058823529412e-01;
/// Error weights of the 5th-order embedded solution.
const ER853: [f64; 12] = [
    0.1312004499419488073250102996e-01,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e+01,
    -0.4957589496572501915214079952e+00,
    0.1664377182454986536961530415e+01,
    -0.3503288487499736816886487290e+00,
    0.3341791187130174790297318841e+00,
    0.8192320648511571246570742613e-01,
    -0.2235530786388629525884427845e-01,
];

/// Stages 14–16 of the continuous extension: weights on k1…k16 (index 12 is k13 = f(t+h)).
const A853_DENSE: [[f64; 16]; 3] = {
    let mut a = [[0.0; 16]; 3];
    a[0][0] = 5.61675022830479523392909219681e-2;
    a[0][6] = 2.53500210216624811088794765333e-1;
    a[0][7] = -2.46239037470802489917441475441e-1;
    a[0][8] = -1.24191423263816360469010140626e-1;
    a[0][9] = 1.5329179827876569731206322685e-1;
    a[0][10] = 8.20105229563468988491666602057e-3;
    a[0][11] = 7.56789766054569976138603589584e-3;
    a[0][12] = -8.298e-3;
    a[1][0] = 3.18346481635021405060768473261e-2;
    a[1][5] = 2.83009096723667755288322961402e-2;
    a[1][6] = 5.35419883074385676223797384372e-2;
    a[1][7] = -5.49237485713909884646569340306e-2;
    a[1][10] = -1.08347328697249322858509316994e-4;
    a[1][11] = 3.82571090835658412954920192323e-4;
    a[1][12] = -3.40465008687404560802977114492e-4;
    a[1][13] = 1.41312443674632500278074618366e-1;
    a[2][0] = -4.28896301583791923408573538692e-1;
    a[2][5] = -4.69762141536116384314449447206e0;
    a[2][6] = 7.68342119606259904184240953878e0;
    a[2][7] = 4.06898981839711007970213554331e0;
    a[2][8] = 3.56727187455281109270669543021e-1;
    a[2][12] = -1.39902416515901462129418009734e-3;
    a[2][13] = 2.9475147891527723389556272149e0;
    a[2][14] = -9.15095847217987001081870187138e0;
    a
};

/// Coefficients d of the continuous extension (rows: rcont5…rcont8; columns: k1…k16).
const D853: [[f64; 16]; 4] = {
    let mut d = [[0.0; 16]; 4];
    let rows: [[f64; 12]; 4] = [
        [
            -0.84289382761090128651353491142e+01,
            0.56671495351937776962531783590e+00,
            -0.30689499459498916912797304727e+01,
            0.23846676565120698287728149680e+01,
            0.21170345824450282767155149946e+01,
            -0.87139158377797299206789907490e+00,
            0.22404374302607882758541771650e+01,
            0.63157877876946881815570249290e+00,
            -0.88990336451333310820698117400e-01,
            0.18148505520854727256656404962e+02,
            -0.91946323924783554000451984436e+01,
            -0.44360363875948939664310572000e+01,
        ],
        [
            0.10427508642579134603413151009e+02,
            0.24228349177525818288430175319e+03,
            0.16520045171727028198505394887e+03,
            -0.37454675472269020279518312152e+03,
            -0.22113666853125306036270938578e+02,
            0.77334326684722638389603898808e+01,
            -0.30674084731089398182061213626e+02,
            -0.93321305264302278729567221706e+01,
            0.15697238121770843886131091075e+02,
            -0.31139403219565177677282850411e+02,
            -0.93529243588444783865713862664e+01,
            0.35816841486394083752465898540e+02,
        ],
        [
            0.19985053242002433820987653617e+02,
            -0.38703730874935176555105901742e+03,
            -0.18917813819516756882830838328e+03,
            0.52780815920542364900561016686e+03,
            -0.11573902539959630126141871134e+02,
            0.68812326946963000169666922661e+01,
            -0.10006050966910838403183860980e+01,
            0.77771377980534432092869265740e+00,
            -0.27782057523535084065932004339e+01,
            -0.60196695231264120758267380846e+02,
            0.84320405506677161018159903784e+02,
            0.11992291136182789328035130030e+02,
        ],
        [
            -0.25693933462703749003312586129e+02,
            -0.15418974869023643374053993627e+03,
            -0.23152937917604549567536039109e+03,
            0.35763911791061412378285349910e+03,
            0.93405324183624310003907691704e+02,
            -0.37458323136451633156875139351e+02,
            0.10409964950896230045147246184e+03,
            0.29840293426660503123344363579e+02,
            -0.43533456590011143754432175058e+02,
            0.96324553959188282948394950600e+02,
            -0.39177261675615439165231486172e+02,
            -0.14972683625798562581422125276e+03,
        ],
    ];
    // Column map of each row's 12 values: k1, k6, k7, k8, k9, k10, k11, k12, k13, k14, k15, k16.
    let cols = [0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];
    let mut r = 0;
    while r < 4 {
        let mut c = 0;
        while c < 12 {
            d[r][cols[c]] = rows[r][c];
            c += 1;
        }
        r += 1;
    }
    d
};

/// The continuous extension of the last accepted step.
struct Dense {
    /// Coefficient vectors rcont1… (5 for dopri5, 8 for dop853).
    r: Vec<Vec<f64>>,
    t0: f64,
    h: f64,
}

impl Dense {
    fn eval(&self, t: f64, out: &mut [f64]) {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let r = &self.r;
        for i in 0..out.len() {
            out[i] = if r.len() == 5 {
                r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])))
            } else {
                r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * (r[4][i] + s * (r[5][i] + s1 * (r[6][i] + s * r[7][i]))))))
            };
        }
    }
}

/// The embedded pair of a run: its stages, error estimator, continuous extension and
/// step-size controller; the step loop around them is shared.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pair {
    Dopri5,
    Dop853,
}

impl Pair {
    /// The pair of `method` (the implicit methods' names fall back to DOPRI5).
    fn of(method: Method) -> Pair {
        match method {
            Method::Dop853 => Pair::Dop853,
            Method::Dopri5 | Method::GenAlpha | Method::Bdf => Pair::Dopri5,
        }
    }

    /// Stage vectors kept: the step's and, for DOP853, those of the continuous extension.
    fn stages(self) -> usize {
        match self {
            Pair::Dopri5 => 7,
            Pair::Dop853 => 16,
        }
    }

    /// Coefficient vectors of the continuous extension.
    fn dense_rows(self) -> usize {
        match self {
            Pair::Dopri5 => 5,
            Pair::Dop853 => 8,
        }
    }

    /// The order the starting step is chosen for.
    fn order(self) -> f64 {
        match self {
            Pair::Dopri5 => 5.0,
            Pair::Dop853 => 8.0,
        }
    }

    /// One step from (t, y) into `ynew`; the scaled error norm.
    #[allow(clippy::too_many_arguments)]
    fn step(
        self,
        dy: &mut Dynamics,
        t: f64,
        y: &[f64],
        h: f64,
        k: &mut [Vec<f64>],
        ynew: &mut [f64],
        ytmp: &mut [f64],
        err_a: &mut [f64],
        err_b: &mut [f64],
        c: &StepControl,
    ) -> Result<f64, Fault> {
        match self {
            Pair::Dopri5 => step5(dy, t, y, h, k, ynew, ytmp, err_a, c),
            Pair::Dop853 => step853(dy, t, y, h, k, ynew, ytmp, err_a, err_b, c),
        }
    }

    /// The continuous extension of the step from (t, y) to (t + h, ynew), into `dense`.
    #[allow(clippy::too_many_arguments)]
    fn dense_output(
        self,
        dy: &mut Dynamics,
        t: f64,
        y: &[f64],
        ynew: &[f64],
        h: f64,
        k: &mut [Vec<f64>],
        knew: &[f64],
        ytmp: &mut [f64],
        dense: &mut Dense,
    ) -> Result<(), Fault> {
        match self {
            Pair::Dop853 => dense853(dy, t, y, ynew, h, k, knew, ytmp, dense),
            Pair::Dopri5 => {
                dense5(y, ynew, h, k, dense);
                dense.t0 = t;
                Ok(())
            }
        }
    }

    /// The divisor of the step after an accepted step with error `err` (`facold`: the last
    /// accepted error); Hairer's codes: PI control for dopri5, I control for dop853.
    fn accepted_factor(self, err: f64, facold: f64) -> f64 {
        let (fac, fmin, fmax) = match self {
            Pair::Dop853 => (err.powf(1.0 / 8.0) / 0.9, 1.0 / 6.0, 1.0 / 0.333),
            Pair::Dopri5 => {
                let beta = 0.04;
                (err.powf(0.2 - beta * 0.75) / facold.powf(beta) / 0.9, 0.1, 5.0)
            }
        };
        fac.clamp(fmin, fmax)
    }

    /// The divisor of the step after a step rejected with error `err`.
    fn rejected_factor(self, err: f64) -> f64 {
        let (expo, fmax) = match self {
            Pair::Dop853 => (1.0 / 8.0, 1.0 / 0.333),
            Pair::Dopri5 => (0.2 - 0.04 * 0.75, 5.0),
        };
        (err.powf(expo) / 0.9).min(fmax)
    }
}

/// The state of an explicit run: the accepted point, the step's stage vectors and buffers,
/// and the step-size controller's memory.
struct Run<'s> {
    s: &'s Settings,
    pair: Pair,
    /// DOPRI5's last stage is f(t + h, y_new) (first same as last).
    fsal: bool,
    k: Vec<Vec<f64>>,
    y: Vec<f64>,
    ynew: Vec<f64>,
    ytmp: Vec<f64>,
    knew: Vec<f64>,
    err_a: Vec<f64>,
    err_b: Vec<f64>,
    dense: Dense,
    stats: Stats,
    t: f64,
    h: f64,
    /// The last failed derivative since the last accepted step.
    last_fault: Option<Fault>,
    facold: f64,
    rejected_last: bool,
    /// The first sample not yet delivered.
    next: usize,
}

/// Integrates from t = 0 to the end time of `s`, calling `sample(dyn, t, y)` at every time
/// of `samples` (ascending). On an early stop the samples taken so far stay delivered.
pub fn integrate(
    dy: &mut Dynamics,
    y0: &[f64],
    s: &Settings,
    samples: &[f64],
    mut sample: impl FnMut(&mut Dynamics, f64, &[f64]),
) -> (Stats, Result<(), StopReason>) {
    let evals0 = dy.evals;
    let mut run = Run::new(s, y0);
    let result = run.integrate(dy, samples, &mut sample);
    let mut stats = run.stats;
    stats.function_evaluations = dy.evals - evals0;
    (stats, result)
}

impl<'s> Run<'s> {
    /// The buffers of a run from `y0` at t = 0.
    fn new(s: &'s Settings, y0: &[f64]) -> Run<'s> {
        let n = y0.len();
        let pair = Pair::of(s.method);
        Run {
            s,
            pair,
            fsal: s.method == Method::Dopri5,
            k: vec![vec![0.0; n]; pair.stages()],
            y: y0.to_vec(),
            ynew: vec![0.0; n],
            ytmp: vec![0.0; n],
            knew: vec![0.0; n],
            err_a: vec![0.0; n],
            err_b: vec![0.0; n],
            dense: Dense { r: vec![vec![0.0; n]; pair.dense_rows()], t0: 0.0, h: 1.0 },
            stats: Stats::default(),
            t: 0.0,
            h: 0.0,
            last_fault: None,
            facold: 1e-4,
            rejected_last: false,
            next: 0,
        }
    }

    /// The step loop: attempts, accepted steps (with impacts at rigid stops) and rejections.
    fn integrate(
        &mut self,
        dy: &mut Dynamics,
        samples: &[f64],
        sample: &mut impl FnMut(&mut Dynamics, f64, &[f64]),
    ) -> Result<(), StopReason> {
        let s = self.s;
        let c = &s.control;
        dy.rhs(self.t, &self.y, &mut self.k[0]).map_err(StopReason::InitialFault)?;
        // Wheels off the runway at the start touch down with an impact; those on it roll.
        dy.arm_contacts(self.t, &self.y);
        self.sample_at_state(dy, samples, sample);
        self.h = match c.first_step {
            Some(h) => h,
            None => initial_step(dy, &self.y, &self.k[0], c, self.pair.order(), &mut self.ytmp, &mut self.knew),
        }
        .min(c.max_step);
        while self.t < c.t_end {
            let t = self.t;
            if self.stats.steps >= c.max_steps {
                return Err(StopReason::TooManySteps { t, steps: self.stats.steps });
            }
            if self.h <= 16.0 * f64::EPSILON * t.abs().max(1.0) {
                return Err(StopReason::StepTooSmall { t, h: self.h, fault: self.last_fault.take(), y: std::mem::take(&mut self.y) });
            }
            let mut last = false;
            if t + self.h >= c.t_end * (1.0 - 1e-14) {
                self.h = c.t_end - t;
                last = true;
            }
            // Conditioning of the constraint rows is judged over the accepted step's evaluations.
            let _ = dy.take_conditioning();
            let attempt =
                self.pair.step(dy, t, &self.y, self.h, &mut self.k, &mut self.ynew, &mut self.ytmp, &mut self.err_a, &mut self.err_b, c);
            let err = match attempt {
                Ok(e) => e,
                Err(f) => {
                    self.retry(f, true);
                    continue;
                }
            };
            if err <= 1.0 {
                let tnew = if last { c.t_end } else { t + self.h };
                // A joint reaching a rigid stop within the step: locate the contact on the
                // dense output, keep the samples before it, apply the impact and restart from
                // there.
                match dy.stop_crossed(tnew, &self.ynew) {
                    Some(row) => self.impact_step(dy, row, tnew, samples, sample)?,
                    None => self.accept(dy, err, tnew, samples, sample)?,
                }
            } else {
                self.stats.rejected_steps += 1;
                self.rejected_last = true;
                self.h /= self.pair.rejected_factor(err);
            }
        }
        Ok(())
    }

    /// A failed derivative rejects the step: retry with a quarter of it (`mark`: the next
    /// accepted step may not grow).
    fn retry(&mut self, f: Fault, mark: bool) {
        self.last_fault = Some(f);
        self.stats.rejected_steps += 1;
        if mark {
            self.rejected_last = true;
        }
        self.h *= 0.25;
    }

    /// Delivers the samples up to the current time at the current state.
    fn sample_at_state(&mut self, dy: &mut Dynamics, samples: &[f64], sample: &mut impl FnMut(&mut Dynamics, f64, &[f64])) {
        while self.next < samples.len() && samples[self.next] <= self.t {
            sample(dy, samples[self.next], &self.y);
            self.next += 1;
        }
    }

    /// Takes the step to `tnew` with error `err`: projection, the rate at the new state,
    /// samples on the dense output, the singularity check and the next step's size.
    fn accept(
        &mut self,
        dy: &mut Dynamics,
        err: f64,
        tnew: f64,
        samples: &[f64],
        sample: &mut impl FnMut(&mut Dynamics, f64, &[f64]),
    ) -> Result<(), StopReason> {
        let changed = match dy.normalize(tnew, &mut self.ynew) {
            Ok(c) => c,
            Err(f) => {
                self.retry(f, true);
                return Ok(());
            }
        };
        // DOPRI5's last stage already is f(t + h, y_new) unless the state was projected.
        if self.fsal && !changed {
            self.knew.copy_from_slice(&self.k[6]);
        } else if let Err(f) = dy.rhs(tnew, &self.ynew, &mut self.knew) {
            self.retry(f, true);
            return Ok(());
        }
        // A joint resting on a stop whose reaction now pulls leaves it.
        if dy.release_stops() {
            if let Err(f) = dy.rhs(tnew, &self.ynew, &mut self.knew) {
                self.retry(f, true);
                return Ok(());
            }
        }
        if self.next < samples.len() && samples[self.next] <= tnew {
            if let Err(f) = self.dense_output(dy) {
                self.retry(f, false);
                return Ok(());
            }
            while self.next < samples.len() && samples[self.next] <= tnew {
                let ts = samples[self.next];
                if ts == tnew {
                    sample(dy, ts, &self.ynew);
                } else {
                    self.dense.eval(ts, &mut self.ytmp);
                    sample(dy, ts, &self.ytmp);
                }
                self.next += 1;
            }
        }
        // Near a singular configuration the index-1 multipliers lose their digits and the
        // motion can leave its assembly branch without any error estimate noticing (the
        // other branch satisfies the same constraints): stop on the step that comes within
        // SINGULAR_PIVOT_RATIO of dependent rows, before the state is taken.
        if let Some((ratio, row)) = dy.take_conditioning() {
            if ratio < SINGULAR_PIVOT_RATIO {
                return Err(StopReason::Singular { t: self.t, row, ratio });
            }
        }
        std::mem::swap(&mut self.y, &mut self.ynew);
        std::mem::swap(&mut self.k[0], &mut self.knew);
        self.t = tnew;
        self.stats.steps += 1;
        self.last_fault = None;
        let mut hnew = self.h / self.pair.accepted_factor(err, self.facold);
        if self.rejected_last {
            hnew = hnew.min(self.h);
        }
        self.facold = err.max(1e-4);
        self.rejected_last = false;
        self.h = hnew.min(self.s.control.max_step);
        Ok(())
    }

    /// The continuous extension of the step from the current point to `ynew`.
    fn dense_output(&mut self, dy: &mut Dynamics) -> Result<(), Fault> {
        let Run { pair, t, h, y, ynew, k, knew, ytmp, dense, .. } = self;
        pair.dense_output(dy, *t, y, ynew, *h, k, knew, ytmp, dense)
    }

    /// The step to `tnew` crosses rigid stop `row`: locate the contact, sample before it,
    /// apply the impact, record it and restart from the state after it.
    fn impact_step(
        &mut self,
        dy: &mut Dynamics,
        row: usize,
        tnew: f64,
        samples: &[f64],
        sample: &mut impl FnMut(&mut Dynamics, f64, &[f64]),
    ) -> Result<(), StopReason> {
        if let Err(f) = dy.rhs(tnew, &self.ynew, &mut self.knew) {
            self.retry(f, false);
            return Ok(());
        }
        if let Err(f) = self.dense_output(dy) {
            self.retry(f, false);
            return Ok(());
        }
        let tc = self.contact_time(dy, row, tnew);
        while self.next < samples.len() && samples[self.next] <= tc {
            self.dense.eval(samples[self.next], &mut self.ytmp);
            sample(dy, samples[self.next], &self.ytmp);
            self.next += 1;
        }
        self.dense.eval(tc, &mut self.ynew);
        let h = self.h;
        if let Err(f) = dy.impact(tc, &mut self.ynew, row) {
            return Err(StopReason::StepTooSmall { t: tc, h, fault: Some(f), y: std::mem::take(&mut self.y) });
        }
        let held = dy.last_held_impulses();
        for (r, impulse, approach) in dy.last_impacts() {
            let rebound = dy.row_rate(tc, &self.ynew, r);
            self.stats.impacts.push(Impact {
                time: tc,
                element: dy.row_element(r),
                impulse,
                approach,
                rebound,
                constraint_impulses: held.clone(),
            });
        }
        let _ = dy.normalize(tc, &mut self.ynew);
        if let Err(f) = dy.rhs(tc, &self.ynew, &mut self.k[0]) {
            return Err(StopReason::StepTooSmall { t: tc, h, fault: Some(f), y: std::mem::take(&mut self.y) });
        }
        std::mem::swap(&mut self.y, &mut self.ynew);
        // A sample at the contact time itself sees the state after the impact.
        self.t = tc;
        self.sample_at_state(dy, samples, sample);
        self.stats.steps += 1;
        self.h = (h * 0.5).max(1e-6 * (self.s.control.t_end - tc).max(f64::EPSILON));
        self.rejected_last = false;
        Ok(())
    }

    /// The time of contact of stop `row` within the step to `tnew`: bisection on the row's
    /// value on the dense output (≤ 0 at t, > 0 at tnew).
    fn contact_time(&mut self, dy: &mut Dynamics, row: usize, tnew: f64) -> f64 {
        let (mut a, mut b) = (self.t, tnew);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            self.dense.eval(m, &mut self.ytmp);
            if dy.row_value(m, &self.ytmp, row) > 0.0 {
                b = m;
            } else {
                a = m;
            }
            if b - a <= 4.0 * f64::EPSILON * b.abs().max(1.0) {
                break;
            }
        }
        a
    }
}

/// Starting step (Hairer's HINIT).
fn initial_step(dy: &mut Dynamics, y: &[f64], f0: &[f64], s: &StepControl, order: f64, ytmp: &mut [f64], f1: &mut [f64]) -> f64 {
    let n = y.len() as f64;
    let sk: Vec<f64> = y.iter().map(|v| s.atol + s.rtol * v.abs()).collect();
    let dnf = f0.iter().zip(&sk).map(|(f, s)| (f / s).powi(2)).sum::<f64>() / n;
    let dny = y.iter().zip(&sk).map(|(v, s)| (v / s).powi(2)).sum::<f64>() / n;
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(s.max_step);
    for i in 0..y.len() {
        ytmp[i] = y[i] + h * f0[i];
    }
    if dy.rhs(h, ytmp, f1).is_err() {
        return h * 1e-3;
    }
    let der2 = (f1.iter().zip(f0).zip(&sk).map(|((a, b), s)| ((a - b) / s).powi(2)).sum::<f64>() / n).sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { (0.01 / der12).powf(1.0 / order) };
    (100.0 * h).min(h1).min(s.max_step)
}

/// The scale of a component's local error, from its values before and after the step.
fn error_scale(c: &StepControl, y: f64, ynew: f64) -> f64 {
    c.atol + c.rtol * y.abs().max(ynew.abs())
}

/// ytmp = y + h Σ_j a_j k_j over the non-zero coefficients (stage vectors combined one at a
/// time, so the inner loop runs over contiguous components).
fn combine(y: &[f64], h: f64, a: &[f64], k: &[Vec<f64>], ytmp: &mut [f64], n: usize) {
    ytmp[..n].fill(0.0);
    for (j, &aj) in a.iter().enumerate() {
        if aj != 0.0 {
            for (t, kj) in ytmp[..n].iter_mut().zip(&k[j][..n]) {
                *t += aj * kj;
            }
        }
    }
    for (t, yi) in ytmp[..n].iter_mut().zip(&y[..n]) {
        *t = yi + h * *t;
    }
}

/// One DOPRI5 step; returns the scaled error norm. k\[0\] holds f(t, y) on entry.
#[allow(clippy::too_many_arguments)]
fn step5(
    dy: &mut Dynamics,
    t: f64,
    y: &[f64],
    h: f64,
    k: &mut [Vec<f64>],
    ynew: &mut [f64],
    ytmp: &mut [f64],
    e: &mut [f64],
    s: &StepControl,
) -> Result<f64, Fault> {
    let n = y.len();
    for st in 1..7 {
        combine(y, h, &D5_A[st][..st], k, ytmp, n);
        dy.rhs(t + D5_C[st] * h, ytmp, &mut k[st])?;
    }
    // Stage 7 was evaluated at the 5th-order solution (FSAL): ytmp is y_new.
    ynew.copy_from_slice(ytmp);
    for i in 0..n {
        let mut acc = 0.0;
        for j in 0..7 {
            acc += D5_E[j] * k[j][i];
        }
        e[i] = h * acc;
    }
    let mut sum = 0.0;
    for i in 0..n {
        let sk = error_scale(s, y[i], ynew[i]);
        sum += (e[i] / sk).powi(2);
    }
    Ok((sum / n as f64).sqrt())
}

fn dense5(y: &[f64], ynew: &[f64], h: f64, k: &[Vec<f64>], d: &mut Dense) {
    for i in 0..y.len() {
        let ydiff = ynew[i] - y[i];
        let bspl = h * k[0][i] - ydiff;
        d.r[0][i] = y[i];
        d.r[1][i] = ydiff;
        d.r[2][i] = bspl;
        d.r[3][i] = ydiff - h * k[6][i] - bspl;
        let mut acc = 0.0;
        for j in 0..7 {
            acc += D5_D[j] * k[j][i];
        }
        d.r[4][i] = h * acc;
    }
    d.h = h;
}

/// One DOP853 step; returns the scaled error norm. k\[0\] holds f(t, y) on entry; k\[1..12\]
/// receive stages 2–12.
#[allow(clippy::too_many_arguments)]
fn step853(
    dy: &mut Dynamics,
    t: f64,
    y: &[f64],
    h: f64,
    k: &mut [Vec<f64>],
    ynew: &mut [f64],
    ytmp: &mut [f64],
    e3: &mut [f64],
    e5: &mut [f64],
    s: &StepControl,
) -> Result<f64, Fault> {
    let n = y.len();
    for st in 1..12 {
        combine(y, h, &A853[st][..st], k, ytmp, n);
        let tt = if st == 11 { t + h } else { t + C853[st] * h };
        dy.rhs(tt, ytmp, &mut k[st])?;
    }
    let mut err3 = 0.0;
    let mut err5 = 0.0;
    for i in 0..n {
        let mut b = 0.0;
        for j in 0..12 {
            if B853[j] != 0.0 {
                b += B853[j] * k[j][i];
            }
        }
        ynew[i] = y[i] + h * b;
        e3[i] = b - BHH1 * k[0][i] - BHH2 * k[8][i] - BHH3 * k[11][i];
        let mut er = 0.0;
        for j in 0..12 {
            if ER853[j] != 0.0 {
                er += ER853[j] * k[j][i];
            }
        }
        e5[i] = er;
        let sk = error_scale(s, y[i], ynew[i]);
        err3 += (e3[i] / sk).powi(2);
        err5 += (e5[i] / sk).powi(2);
    }
    let mut deno = err5 + 0.01 * err3;
    if deno <= 0.0 {
        deno = 1.0;
    }
    Ok(h.abs() * err5 * (1.0 / (n as f64 * deno)).sqrt())
}

/// The 7th-order continuous extension of an accepted DOP853 step (three more stages).
#[allow(clippy::too_many_arguments)]
fn dense853(
    dy: &mut Dynamics,
    t: f64,
    y: &[f64],
    ynew: &[f64],
    h: f64,
    k: &mut [Vec<f64>],
    knew: &[f64],
    ytmp: &mut [f64],
    d: &mut Dense,
) -> Result<(), Fault> {
    let n = y.len();
    // Stage values by DOP853 numbering, 0-based: 0..12 step, 12 = f(t+h), 13..16 dense.
    k[12].copy_from_slice(knew);
    for (r, st) in [(0usize, 13usize), (1, 14), (2, 15)] {
        combine(y, h, &A853_DENSE[r][..st], k, ytmp, n);
        dy.rhs(t + C853[st] * h, ytmp, &mut k[st])?;
    }
    for i in 0..n {
        let ydiff = ynew[i] - y[i];
        let bspl = h * k[0][i] - ydiff;
        d.r[0][i] = y[i];
        d.r[1][i] = ydiff;
        d.r[2][i] = bspl;
        d.r[3][i] = ydiff - h * knew[i] - bspl;
        for (row, dr) in D853.iter().enumerate() {
            let mut acc = 0.0;
            for j in 0..16 {
                if dr[j] != 0.0 {
                    acc += dr[j] * k[j][i];
                }
            }
            d.r[4 + row][i] = h * acc;
        }
    }
    d.t0 = t;
    d.h = h;
    Ok(())
}
