//! `apply_limits`: motor-limits' [`motor_limits::MotorModel::apply`] over numpy arrays.

use motor_limits::{LimitMode, MAX_MOTORS, MotorModel};
use numpy::{IntoPyArray, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::prelude::*;

use crate::arrays::to_vec;
use crate::errors::{Error, Result};
use crate::settings::motor_params;

/// Limits torques `tau` (N m) at joint speeds `qdot` (rad/s): shape `(n,)` for one robot or
/// `(batch, n)` for a batch of robots (each row limited on its own), `n <= 64`. Returns the
/// limited torques in a new array of the same shape.
#[pyfunction]
#[pyo3(signature = (tau, qdot, mode="voltage-and-power", params=None, params_json=None))]
pub(crate) fn apply_limits<'py>(
    py: Python<'py>,
    tau: PyReadonlyArrayDyn<'py, f64>,
    qdot: PyReadonlyArrayDyn<'py, f64>,
    mode: &str,
    params: Option<&str>,
    params_json: Option<&str>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mode: LimitMode = mode.parse().map_err(Error::Limits)?;
    let model = MotorModel::new(motor_params(params, params_json)?).map_err(Error::Limits)?;
    let (mut torque, shape) = to_vec(&tau);
    let (speed, speed_shape) = to_vec(&qdot);
    if speed_shape != shape {
        return Err(Error::Shape {
            what: "qdot",
            expected: format!("{shape:?} (the shape of tau)"),
            got: speed_shape,
        }
        .into());
    }
    let motors = match shape.as_slice() {
        [n] | [_, n] if (1..=MAX_MOTORS).contains(n) => *n,
        _ => {
            return Err(Error::Shape {
                what: "tau",
                expected: format!("(n,) or (batch, n) with 1 <= n <= {MAX_MOTORS}"),
                got: shape,
            }
            .into());
        }
    };
    py.detach(|| -> Result<()> {
        for (t, w) in torque
            .chunks_exact_mut(motors)
            .zip(speed.chunks_exact(motors))
        {
            model.apply(mode, t, w)?;
        }
        Ok(())
    })?;
    let out = numpy::ndarray::ArrayD::from_shape_vec(shape.clone(), torque).map_err(|_| {
        Error::Shape {
            what: "tau",
            expected: "a consistent shape".into(),
            got: shape,
        }
    })?;
    Ok(out.into_pyarray(py))
}
