//! The paper's closed loop of the two FMUs, as the project's master runs it (src/master/mod.rs:
//! at each point t_k = k h the Gauss-Seidel exchange x, v -> controller, u -> plant, a ->
//! controller, then both steps, plant first, from t_k to t_{k+1}), with every Real output of
//! both FMUs recorded, and the FMU states of both saved at one point or resumed from there.

use crate::slave::{Slave, Values};
use fmu_controller::variables::ControllerVar as C;
use fmu_plant::variables::PlantVar as P;
use model_description::{Kind, ModelDescription};

/// The Real outputs of `md` by value reference and name.
pub fn real_outputs(md: &ModelDescription) -> Vec<(u32, &'static str)> {
    md.outputs()
        .filter(|(_, v)| matches!(v.kind, Kind::Real { .. }))
        .map(|(vr, v)| (vr, v.name))
        .collect()
}

/// The trace's columns: t, the plant's Real outputs, the controller's.
pub fn header() -> Vec<String> {
    let plant = real_outputs(&fmu_plant::fmu_info().description);
    let controller = real_outputs(&fmu_controller::fmu_info().description);
    std::iter::once("t".to_owned())
        .chain(plant.iter().map(|(_, n)| format!("plant.{n}")))
        .chain(controller.iter().map(|(_, n)| format!("controller.{n}")))
        .collect()
}

/// Takes the serialized FMU states of the plant and the controller.
pub type SaveStates<'a> = &'a mut dyn FnMut(Vec<u8>, Vec<u8>) -> Result<(), String>;

/// A run of `n` steps of `h` from point `first` (0: from initialization; otherwise the point
/// both instances were restored at), every point's row handed to `record`; at point
/// `save_at`, before its exchange, both instances' serialized FMU states go to `save`.
pub struct Run<'a> {
    pub h: f64,
    pub n: usize,
    pub first: usize,
    pub save_at: Option<(usize, SaveStates<'a>)>,
}

/// The Gauss-Seidel exchange at one point: x, v -> controller, u -> plant, a -> controller.
pub fn exchange(
    plant: &mut (impl Values + ?Sized),
    controller: &mut (impl Values + ?Sized),
) -> Result<(), String> {
    let (mut xv, mut u, mut a) = ([0.0; 2], [0.0], [0.0]);
    plant.get_real(&[P::X.vr(), P::Vel.vr()], &mut xv)?;
    controller.set_real(&[C::X.vr(), C::Vel.vr()], &xv)?;
    controller.get_real(&[C::U.vr()], &mut u)?;
    plant.set_real(&[P::U.vr()], &u)?;
    plant.get_real(&[P::A.vr()], &mut a)?;
    controller.set_real(&[C::A.vr()], &a)
}

/// The Real outputs of the plant, then the controller's, into `row` (as long as both lists).
pub fn outputs(
    plant: &mut (impl Values + ?Sized),
    controller: &mut (impl Values + ?Sized),
    row: &mut [f64],
) -> Result<(), String> {
    let vrs =
        |md: &ModelDescription| -> Vec<u32> { real_outputs(md).iter().map(|o| o.0).collect() };
    let plant_out = vrs(&fmu_plant::fmu_info().description);
    let controller_out = vrs(&fmu_controller::fmu_info().description);
    let (p, c) = row.split_at_mut(plant_out.len());
    plant.get_real(&plant_out, p)?;
    controller.get_real(&controller_out, c)
}

/// t_k = k h, as the project's masters and fmpy compute it.
fn point(k: usize, h: f64) -> f64 {
    k as f64 * h
}

pub fn run(
    plant: &mut dyn Slave,
    controller: &mut dyn Slave,
    mut run: Run<'_>,
    mut record: impl FnMut(Vec<f64>) -> Result<(), String>,
) -> Result<(), String> {
    let width = header().len();
    for k in run.first..=run.n {
        if let Some((at, save)) = run.save_at.as_mut()
            && *at == k
        {
            save(plant.serialize_state()?, controller.serialize_state()?)?;
        }
        exchange(plant, controller)?;
        let t = point(k, run.h);
        let mut row = vec![t; width];
        outputs(plant, controller, &mut row[1..])?;
        record(row)?;
        if k < run.n {
            let dt = point(k + 1, run.h) - t;
            plant.do_step(t, dt)?;
            controller.do_step(t, dt)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A slave whose every Real is one cell of a table and whose step integrates cell 0
    /// (plant: x += v dt, v += (u - v) dt; controller: u = -x - v), enough to check the order
    /// of the exchange and that a resumed run continues the saved one exactly.
    struct Toy {
        values: Vec<f64>,
        plant: bool,
    }

    impl Values for Toy {
        fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
            if !self.plant {
                let (x, v) = (
                    self.values[C::X.vr() as usize],
                    self.values[C::Vel.vr() as usize],
                );
                self.values[C::U.vr() as usize] = -x - v;
            }
            for (o, vr) in out.iter_mut().zip(vrs) {
                *o = self.values[*vr as usize];
            }
            Ok(())
        }
        fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
            for (vr, x) in vrs.iter().zip(values) {
                self.values[*vr as usize] = *x;
            }
            Ok(())
        }
    }

    impl Slave for Toy {
        fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
            if self.plant {
                let (x, v, u) = (P::X.vr(), P::Vel.vr(), P::U.vr());
                let (xv, vv, uv) = (
                    self.values[x as usize],
                    self.values[v as usize],
                    self.values[u as usize],
                );
                self.values[x as usize] = xv + vv * h;
                self.values[v as usize] = vv + (uv - vv) * h;
                self.values[P::A.vr() as usize] = uv - vv;
            }
            Ok(())
        }
        fn serialize_state(&mut self) -> Result<Vec<u8>, String> {
            Ok(self.values.iter().flat_map(|x| x.to_le_bytes()).collect())
        }
        fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
            self.values = bytes
                .chunks(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect();
            Ok(())
        }
    }

    fn toys() -> (Toy, Toy) {
        let n = 256;
        let mut plant = Toy {
            values: vec![0.0; n],
            plant: true,
        };
        plant.values[P::X.vr() as usize] = 1.0;
        let controller = Toy {
            values: vec![0.0; n],
            plant: false,
        };
        (plant, controller)
    }

    #[test]
    fn a_resumed_run_continues_the_saved_one_bit_for_bit() {
        let (mut plant, mut controller) = toys();
        let (mut full, mut saved) = (Vec::new(), None);
        let mut save = |p: Vec<u8>, c: Vec<u8>| {
            saved = Some((p, c));
            Ok(())
        };
        let run_all = Run {
            h: 0.1,
            n: 40,
            first: 0,
            save_at: Some((25, &mut save)),
        };
        run(&mut plant, &mut controller, run_all, |r| {
            full.push(r);
            Ok(())
        })
        .unwrap();
        assert_eq!(full.len(), 41);
        assert_eq!(full[0][0], 0.0);
        assert_eq!(full[40][0], 40.0 * 0.1);
        let (p, c) = saved.expect("saved at point 25");
        let (mut plant, mut controller) = toys();
        plant.restore_state(&p).unwrap();
        controller.restore_state(&c).unwrap();
        let mut resumed = Vec::new();
        let run_rest = Run {
            h: 0.1,
            n: 40,
            first: 25,
            save_at: None,
        };
        run(&mut plant, &mut controller, run_rest, |r| {
            resumed.push(r);
            Ok(())
        })
        .unwrap();
        assert_eq!(resumed, full[25..]);
        // The loop moves: x decays from 1 under u = -x - v.
        let x = header().iter().position(|c| c == "plant.x").unwrap();
        assert!(full[40][x].abs() < 0.5 && full[40][x] != full[0][x]);
    }
}
