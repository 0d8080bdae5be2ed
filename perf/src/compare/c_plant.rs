//! The hand-written C plant of perf/c/lugre_plant.c: compiled by the system C compiler, and the
//! substep count its first-order scheme needs to reach the accuracy target.

use crate::driver::{self, CFirstOrder, max_abs_diff};
use crate::ffi::CPlantLibrary;
use lugre_servo::package;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The optimisation levels the C RODAS4 is compiled at: `-O2`, the harness's reference since its
/// first run, and `-O3`, what a C project's release build commonly uses (CMake's `Release`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum COpt {
    O2,
    O3,
}

impl COpt {
    /// The compiler flag.
    pub const fn flag(self) -> &'static str {
        match self {
            COpt::O2 => "-O2",
            COpt::O3 => "-O3",
        }
    }
}

/// Compiles perf/c/lugre_plant.c with the system C compiler (`$CC`, else `cc`) at `opt` into
/// `out_dir`; no contraction into fused multiply-adds, so that it rounds as the Rust plant does.
pub fn build_c_library(out_dir: &Path, opt: COpt) -> Result<PathBuf, String> {
    let src = package::workspace_root()?.join("perf/c/lugre_plant.c");
    std::fs::create_dir_all(out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let out = out_dir.join(format!(
        "liblugre_plant_c{}-{}.so",
        opt.flag(),
        std::process::id()
    ));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args([opt.flag(), "-ffp-contract=off", "-fPIC", "-shared", "-o"])
        .arg(&out)
        .arg(&src)
        .arg("-lm")
        .status()
        .map_err(|e| format!("cannot run {cc}: {e}"))?;
    if !status.success() {
        return Err(format!(
            "{cc} {} failed on {} ({status})",
            opt.flag(),
            src.display()
        ));
    }
    Ok(out)
}

/// The tries of the substep search so far: the most substeps found to fail, the fewest found to
/// pass, and every try in order.
#[derive(Default)]
struct Bracket {
    pass: Option<(u32, f64)>,
    fail: Option<(u32, f64)>,
    tries: Vec<(u32, f64)>,
}

impl Bracket {
    fn add(&mut self, n: u32, e: f64, target: f64) {
        if e.is_finite() && e <= target {
            self.pass = Some((n, e));
        } else {
            self.fail = Some((n, e));
        }
        self.tries.push((n, e));
    }

    /// The fewest passing within 2% of the most failing.
    fn closed(&self) -> bool {
        matches!((self.pass, self.fail), (Some((np, _)), Some((nf, _)))
            if np > nf && f64::from(np - nf) <= (0.02 * f64::from(np)).max(1.0))
    }

    /// The exponent p of the power law e = c n^-p through the last two finite tries (1 before).
    fn order(&self) -> f64 {
        let finite: Vec<(u32, f64)> = self
            .tries
            .iter()
            .copied()
            .filter(|x| x.1.is_finite())
            .collect();
        match finite.as_slice() {
            [.., (n1, e1), (n2, e2)] if n1 != n2 && *e1 > 0.0 && *e2 > 0.0 => {
                ((e1 / e2).ln() / (f64::from(*n2) / f64::from(*n1)).ln()).clamp(0.5, 4.0)
            }
            _ => 1.0,
        }
    }

    /// The next try after `n` with error `e`: the power law's prediction aimed a little high so
    /// that it passes, kept inside the bracket (its geometric middle, or 4 n without a pass).
    fn next(&self, n: u32, e: f64, target: f64) -> f64 {
        let guess = if e.is_finite() && e > 0.0 {
            f64::from(n) * (e / target).powf(1.0 / self.order())
        } else {
            f64::from(n) * 4.0
        };
        let lo = self.fail.map_or(1.0, |x| f64::from(x.0));
        let hi = self.pass.map_or(f64::INFINITY, |x| f64::from(x.0));
        let next = (guess * 1.01).ceil();
        if next > lo && next < hi {
            next
        } else if hi.is_finite() {
            (lo * hi).sqrt().ceil()
        } else {
            lo * 4.0
        }
    }
}

/// The substep count with which the C first-order scheme just reaches `target`, and its error.
/// A run at n ~ 1e4 takes seconds, so the search is short: each guess comes from the power law
/// of a first-order scheme's error in n, fitted to the last two tries.
pub fn first_order_substeps(
    lib: &CPlantLibrary,
    params: &[f64],
    h: f64,
    us: &[f64],
    x_ref: &[f64],
    target: f64,
) -> Result<(u32, f64), String> {
    let mut xs = vec![0.0; us.len()];
    let mut error_with = |n: u32| -> Result<f64, String> {
        let mut s = CFirstOrder {
            plant: lib.plant(params)?,
            n,
        };
        driver::drive(&mut s, h, us, &mut xs)?;
        Ok(max_abs_diff(&xs, x_ref))
    };
    let mut bracket = Bracket::default();
    let mut n = 256u32;
    for _ in 0..12 {
        let e = error_with(n)?;
        bracket.add(n, e, target);
        if bracket.closed() {
            break;
        }
        let next = bracket.next(n, e, target);
        if next >= f64::from(1u32 << 24) {
            return Err(format!(
                "the first-order scheme misses {target:e} m even at n = {n}"
            ));
        }
        n = (next as u32).max(1);
    }
    bracket
        .pass
        .ok_or_else(|| format!("no substep count reached {target:e} m"))
}
