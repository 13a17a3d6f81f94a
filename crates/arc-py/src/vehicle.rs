//! Vehicle and Payload as frozen Python classes.

use numpy::PyArray2;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping, PyTuple};

use arc_core::airframe::{Layout, Rotor};

use crate::arrays::{
    arg_g, arg_mass, boolean, matrix3, opt_arm, opt_cq, opt_ct, opt_g, opt_mass, opt_rotor_height,
    opt_rotor_radius, real, string, type_name, vector,
};
use crate::errors::{param, ParameterError};

/// A `quadarc.Vehicle` argument called `name`, copied out; a TypeError naming it otherwise.
pub fn vehicle_named(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<arc_core::Vehicle> {
    match obj.cast::<PyVehicle>() {
        Ok(v) => Ok(v.get().inner),
        Err(_) => Err(PyTypeError::new_err(format!(
            "{name} must be a quadarc.Vehicle, got {}",
            type_name(obj)
        ))),
    }
}

/// The `vehicle` argument (for `#[pyo3(from_py_with = ...)]`).
pub fn arg_vehicle(obj: &Bound<'_, PyAny>) -> PyResult<arc_core::Vehicle> {
    vehicle_named(obj, "vehicle")
}

/// The optional `vehicle` argument: None or a Vehicle.
pub fn opt_vehicle(obj: &Bound<'_, PyAny>) -> PyResult<Option<arc_core::Vehicle>> {
    if obj.is_none() {
        Ok(None)
    } else {
        vehicle_named(obj, "vehicle").map(Some)
    }
}

/// The `payload` argument.
pub fn arg_payload(obj: &Bound<'_, PyAny>) -> PyResult<arc_core::Payload> {
    match obj.cast::<PyPayload>() {
        Ok(p) => Ok(p.get().inner),
        Err(_) => Err(PyTypeError::new_err(format!(
            "payload must be a quadarc.Payload, got {}",
            type_name(obj)
        ))),
    }
}

/// arc-core checks each parameter alone; their ratios must be usable too: Θ of the design
/// model finite and > 0 and the hover command finite, or every controller and plant built from
/// the vehicle computes with infinities or zeros.
fn checked(v: arc_core::Vehicle) -> PyResult<PyVehicle> {
    let theta = v.theta();
    if !theta.iter().all(|t| t.is_finite() && *t > 0.0) || !v.hover_collective().is_finite() {
        return Err(ParameterError::new_err(format!(
            "mass, inertia, rotors: the design model's Θ = [k1/m, k2/Ixx, k3/Iyy, k4/Izz] \
             must be finite and > 0 and the hover command finite, got Θ = {theta:?}, \
             hover w² = {:?}",
            v.hover_collective()
        )));
    }
    Ok(PyVehicle { inner: v })
}

/// The layout named `name`.
fn layout_named(obj: &Bound<'_, PyAny>) -> PyResult<Layout> {
    let name = string(obj, "layout")?;
    LAYOUTS
        .iter()
        .find(|l| l.name() == name)
        .copied()
        .ok_or_else(|| {
            ParameterError::new_err(format!(
                "layout must be one of 'plus', 'x', got {name:?} (give rotors for any other)"
            ))
        })
}

const LAYOUTS: [Layout; 2] = [Layout::Plus, Layout::X];

/// `rotors`: four mappings with keys x, y (m, body frame, x forward, y left), ccw (bool), ct (N),
/// cq (N m), and optionally z (m, up; default 0) and radius (m; None or missing: not known).
fn rotors_arg(obj: &Bound<'_, PyAny>) -> PyResult<[Rotor; 4]> {
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "rotors must be a sequence of 4 mappings ({KEYS_IN_WORDS}), got {}",
                type_name(obj)
            ))
        })?
        .collect::<PyResult<_>>()?;
    if items.len() != 4 {
        return Err(ParameterError::new_err(format!(
            "rotors must hold 4 rotors, got {}",
            items.len()
        )));
    }
    let mut out = [Rotor::default(); 4];
    for (i, (item, o)) in items.iter().zip(out.iter_mut()).enumerate() {
        let d = item.cast::<PyMapping>().map_err(|_| {
            PyTypeError::new_err(format!(
                "rotors[{i}] must be a mapping with keys {KEYS_IN_WORDS}, got {}",
                type_name(item)
            ))
        })?;
        for k in d.keys()?.iter() {
            let known = k.extract::<String>().is_ok_and(|s| {
                ROTOR_KEYS.contains(&s.as_str()) || OPTIONAL_KEYS.contains(&s.as_str())
            });
            if !known {
                return Err(PyTypeError::new_err(format!(
                    "rotors[{i}]: unknown key {}; the keys are {KEYS_IN_WORDS}",
                    k.repr().map(|r| r.to_string()).unwrap_or_default()
                )));
            }
        }
        let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
            if d.contains(k)? {
                d.get_item(k)
            } else {
                Err(PyTypeError::new_err(format!(
                    "rotors[{i}] needs {k:?} (keys {KEYS_IN_WORDS})"
                )))
            }
        };
        // Absent or None: z in the centre of mass's plane, the radius not known.
        let optional = |k: &str| -> PyResult<f64> {
            match d.contains(k)? {
                true => {
                    let v = d.get_item(k)?;
                    if v.is_none() {
                        Ok(0.0)
                    } else {
                        real(&v, &format!("rotors[{i}].{k}"))
                    }
                }
                false => Ok(0.0),
            }
        };
        *o = Rotor {
            x: real(&get("x")?, &format!("rotors[{i}].x"))?,
            y: real(&get("y")?, &format!("rotors[{i}].y"))?,
            z: optional("z")?,
            ccw: boolean(&get("ccw")?, &format!("rotors[{i}].ccw"))?,
            ct: real(&get("ct")?, &format!("rotors[{i}].ct"))?,
            cq: real(&get("cq")?, &format!("rotors[{i}].cq"))?,
            radius: optional("radius")?,
        };
    }
    Ok(out)
}

const ROTOR_KEYS: [&str; 5] = ["x", "y", "ccw", "ct", "cq"];
const OPTIONAL_KEYS: [&str; 2] = ["z", "radius"];
const KEYS_IN_WORDS: &str = "x, y, ccw, ct, cq and optionally z, radius";

fn rotor_dicts<'py>(py: Python<'py>, v: &arc_core::Vehicle) -> PyResult<Vec<Bound<'py, PyDict>>> {
    v.rotors()
        .iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("x", r.x)?;
            d.set_item("y", r.y)?;
            d.set_item("z", r.z)?;
            d.set_item("ccw", r.ccw)?;
            d.set_item("ct", r.ct)?;
            d.set_item("cq", r.cq)?;
            d.set_item("radius", known(r.radius))?;
            Ok(d)
        })
        .collect()
}

/// A radius as Python has it: None when not known (0).
fn known(radius: f64) -> Option<f64> {
    (radius > 0.0).then_some(radius)
}

/// The four rotors' common value of `f`, if they share one.
fn common(v: &arc_core::Vehicle, f: fn(&Rotor) -> f64) -> Option<f64> {
    let [a, rest @ ..] = v.rotors();
    let first = f(a);
    rest.iter()
        .all(|r| f(r).to_bits() == first.to_bits())
        .then_some(first)
}

/// The rotors' common hub height and radius (0 where they differ).
fn common_plane(v: &arc_core::Vehicle) -> (f64, f64) {
    (
        common(v, |r| r.z).unwrap_or(0.0),
        common(v, |r| r.radius).unwrap_or(0.0),
    )
}

fn matrix4<'py>(py: Python<'py>, m: [[f64; 4]; 4]) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = m.iter().map(|r| r.to_vec()).collect();
    #[allow(clippy::expect_used)] // 4×4 rows of equal length cannot fail
    PyArray2::from_vec2(py, &rows).expect("4x4")
}

/// Four equal rotors: layout, ct, cq, arm and their (hub height, radius).
type EqualRotors = (Layout, f64, f64, f64, (f64, f64));

/// The vehicle from either four equal rotors in a layout, with their common hub height and
/// radius, or the rotors one by one.
#[allow(clippy::too_many_arguments)]
fn build(
    mass: f64,
    inertia: nalgebra::Matrix3<f64>,
    g: f64,
    uniform: Option<EqualRotors>,
    rotors: Option<[Rotor; 4]>,
) -> PyResult<PyVehicle> {
    let v = match (uniform, rotors) {
        (Some((l, ct, cq, arm, (z, radius))), None) => {
            arc_core::Vehicle::with_layout(l, mass, inertia, ct, cq, arm, g)
                .and_then(|v| v.with_rotor_plane(z, radius))
        }
        (None, Some(r)) => arc_core::Vehicle::from_rotors(mass, inertia, r, g),
        _ => {
            return Err(PyTypeError::new_err(
                "give either ct, cq and arm (with layout) or rotors",
            ))
        }
    };
    checked(v.map_err(param)?)
}

/// rotor_radius and rotor_height are the layout's: with rotors each rotor gives its own.
fn refuse_plane_with_rotors(radius: Option<f64>, height: Option<f64>) -> PyResult<()> {
    if radius.is_some() || height.is_some() {
        return Err(PyTypeError::new_err(
            "rotor_radius and rotor_height are for four equal rotors (ct, cq, arm); with rotors \
             give each rotor's radius and z",
        ));
    }
    Ok(())
}

/// What `__reduce__` returns to rebuild through `copyreg.__newobj_ex__`: the function and its
/// (class, args, kwargs).
type NewObjEx<'py> = (
    Bound<'py, PyAny>,
    (Bound<'py, PyAny>, Bound<'py, PyTuple>, Bound<'py, PyDict>),
);

/// Physical parameters of a quadrotor: four equal rotors in a layout, or four rotors anywhere
/// (validated on construction).
#[pyclass(module = "quadarc", name = "Vehicle", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyVehicle {
    pub inner: arc_core::Vehicle,
}

#[pymethods]
impl PyVehicle {
    #[new]
    #[pyo3(signature = (*, mass, inertia, ct = None, cq = None, arm = None, g = 9.81, layout = None, rotors = None, rotor_radius = None, rotor_height = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        #[pyo3(from_py_with = arg_mass)] mass: f64,
        inertia: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = opt_ct)] ct: Option<f64>,
        #[pyo3(from_py_with = opt_cq)] cq: Option<f64>,
        #[pyo3(from_py_with = opt_arm)] arm: Option<f64>,
        #[pyo3(from_py_with = arg_g)] g: f64,
        layout: Option<&Bound<'_, PyAny>>,
        rotors: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = opt_rotor_radius)] rotor_radius: Option<f64>,
        #[pyo3(from_py_with = opt_rotor_height)] rotor_height: Option<f64>,
    ) -> PyResult<Self> {
        let i = matrix3(inertia, "inertia")?;
        let layout = match layout {
            Some(l) if !l.is_none() => Some(layout_named(l)?),
            _ => None,
        };
        match rotors {
            Some(r) if !r.is_none() => {
                if ct.is_some() || cq.is_some() || arm.is_some() || layout.is_some() {
                    return Err(PyTypeError::new_err(
                        "give either rotors or ct, cq, arm and layout, not both",
                    ));
                }
                refuse_plane_with_rotors(rotor_radius, rotor_height)?;
                build(mass, i, g, None, Some(rotors_arg(r)?))
            }
            _ => match (ct, cq, arm) {
                (Some(ct), Some(cq), Some(arm)) => build(
                    mass,
                    i,
                    g,
                    Some((
                        layout.unwrap_or(Layout::Plus),
                        ct,
                        cq,
                        arm,
                        (rotor_height.unwrap_or(0.0), rotor_radius.unwrap_or(0.0)),
                    )),
                    None,
                ),
                _ => Err(PyTypeError::new_err(
                    "Vehicle() needs ct, cq and arm (four equal rotors in a layout) or rotors",
                )),
            },
        }
    }

    /// The QBall2 of the paper's Section IV.
    #[staticmethod]
    fn qball2() -> Self {
        Self {
            inner: arc_core::Vehicle::qball2(),
        }
    }

    /// The Crazyflie 2.x with RotorPy's parameters (sources in docs/vehicles.md).
    #[staticmethod]
    fn crazyflie() -> PyResult<Self> {
        checked(arc_core::Vehicle::crazyflie().map_err(param)?)
    }

    /// The AscTec Hummingbird with RotorPy's parameters (sources in docs/vehicles.md).
    #[staticmethod]
    fn hummingbird() -> PyResult<Self> {
        checked(arc_core::Vehicle::hummingbird().map_err(param)?)
    }

    /// The preset called `name`: 'qball2', 'crazyflie' or 'hummingbird'.
    #[staticmethod]
    fn preset(name: &Bound<'_, PyAny>) -> PyResult<Self> {
        let n = string(name, "name")?;
        match arc_core::vehicle::preset(&n) {
            Some(v) => checked(v.map_err(param)?),
            None => {
                let known: Vec<&str> = arc_core::vehicle::PRESETS.iter().map(|(k, _)| *k).collect();
                Err(ParameterError::new_err(format!(
                    "unknown vehicle preset {n:?}; the presets are: {}",
                    known.join(", ")
                )))
            }
        }
    }

    /// The names of the presets.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        arc_core::vehicle::PRESETS.iter().map(|(k, _)| *k).collect()
    }

    /// A vehicle from a TOML file whose keys are the constructor's (or a `[vehicle]` table):
    /// quadarc.vehicle_file.load.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let m = py.import("quadarc.vehicle_file")?;
        Ok(m.getattr("load")?.call1((path,))?.unbind())
    }

    /// Write this vehicle to a TOML file `from_file` reads back to the same bits:
    /// quadarc.vehicle_file.save.
    fn to_file(slf: &Bound<'_, Self>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let m = slf.py().import("quadarc.vehicle_file")?;
        m.getattr("save")?.call1((slf, path))?;
        Ok(())
    }

    /// A copy with some parameters changed (keyword arguments as in the constructor). Giving
    /// rotors replaces the layout; giving ct, cq, arm or layout on a vehicle whose rotors differ
    /// needs all of ct, cq and arm. rotor_radius and rotor_height set every rotor's; the rotors'
    /// radius and height are kept otherwise (made equal from rotors whose radii or heights
    /// differ, the equal rotors have none known, 0, unless given).
    #[pyo3(signature = (*, mass = None, inertia = None, ct = None, cq = None, arm = None, g = None, layout = None, rotors = None, rotor_radius = None, rotor_height = None))]
    #[allow(clippy::too_many_arguments)]
    fn replace(
        &self,
        #[pyo3(from_py_with = opt_mass)] mass: Option<f64>,
        inertia: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = opt_ct)] ct: Option<f64>,
        #[pyo3(from_py_with = opt_cq)] cq: Option<f64>,
        #[pyo3(from_py_with = opt_arm)] arm: Option<f64>,
        #[pyo3(from_py_with = opt_g)] g: Option<f64>,
        layout: Option<&Bound<'_, PyAny>>,
        rotors: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = opt_rotor_radius)] rotor_radius: Option<f64>,
        #[pyo3(from_py_with = opt_rotor_height)] rotor_height: Option<f64>,
    ) -> PyResult<Self> {
        let v = &self.inner;
        let i = match inertia {
            Some(obj) if !obj.is_none() => matrix3(obj, "inertia")?,
            _ => v.inertia(),
        };
        let (m, g) = (mass.unwrap_or(v.mass()), g.unwrap_or(v.g()));
        let layout = match layout {
            Some(l) if !l.is_none() => Some(layout_named(l)?),
            _ => None,
        };
        if let Some(r) = rotors.filter(|r| !r.is_none()) {
            if ct.is_some() || cq.is_some() || arm.is_some() || layout.is_some() {
                return Err(PyTypeError::new_err(
                    "give either rotors or ct, cq, arm and layout, not both",
                ));
            }
            refuse_plane_with_rotors(rotor_radius, rotor_height)?;
            return build(m, i, g, None, Some(rotors_arg(r)?));
        }
        let changes_rotors = ct.is_some() || cq.is_some() || arm.is_some() || layout.is_some();
        // The rotors' plane is kept unless given (equal rotors made from unequal ones keep
        // theirs only if the four agree).
        let (z0, r0) = common_plane(v);
        let plane = (rotor_height.unwrap_or(z0), rotor_radius.unwrap_or(r0));
        match (v.uniform(), changes_rotors) {
            (Some(u), _) => build(
                m,
                i,
                g,
                Some((
                    layout.unwrap_or(u.layout),
                    ct.unwrap_or(u.ct),
                    cq.unwrap_or(u.cq),
                    arm.unwrap_or(u.arm),
                    plane,
                )),
                None,
            ),
            (None, false) => {
                let mut rotors = *v.rotors();
                for r in &mut rotors {
                    r.z = rotor_height.unwrap_or(r.z);
                    r.radius = rotor_radius.unwrap_or(r.radius);
                }
                build(m, i, g, None, Some(rotors))
            }
            (None, true) => match (ct, cq, arm) {
                (Some(ct), Some(cq), Some(arm)) => build(
                    m,
                    i,
                    g,
                    Some((layout.unwrap_or(Layout::Plus), ct, cq, arm, plane)),
                    None,
                ),
                _ => Err(PyTypeError::new_err(
                    "this vehicle's rotors differ: replacing them by equal ones needs ct, cq and arm",
                )),
            },
        }
    }

    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass()
    }
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let m = self.inner.inertia();
        let rows: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..3).map(|j| m[(i, j)]).collect())
            .collect();
        #[allow(clippy::expect_used)] // 3×3 rows of equal length cannot fail
        PyArray2::from_vec2(py, &rows).expect("3x3")
    }
    /// Thrust of one rotor at full command (N); the mean of the four if they differ.
    #[getter]
    fn ct(&self) -> f64 {
        self.inner.ct()
    }
    /// Reaction torque of one rotor at full command (N m); the mean if they differ.
    #[getter]
    fn cq(&self) -> f64 {
        self.inner.cq()
    }
    /// Distance from the centre of mass to each rotor (m); the mean if they differ.
    #[getter]
    fn arm(&self) -> f64 {
        self.inner.arm()
    }
    #[getter]
    fn g(&self) -> f64 {
        self.inner.g()
    }
    /// 'plus' or 'x' for four equal rotors in that layout, None for rotors given one by one.
    #[getter]
    fn layout(&self) -> Option<&'static str> {
        self.inner.uniform().map(|u| u.layout.name())
    }
    /// Every rotor's radius (m) if the four have one and it is known, else None.
    #[getter]
    fn rotor_radius(&self) -> Option<f64> {
        common(&self.inner, |r| r.radius).and_then(known)
    }
    /// Every rotor's hub height above the centre of mass along body z (m) if the four share
    /// one, else None.
    #[getter]
    fn rotor_height(&self) -> Option<f64> {
        common(&self.inner, |r| r.z)
    }
    /// The four rotors: dicts with x, y, z (m, x forward, y left, z up), ccw, ct (N), cq (N m),
    /// radius (m, None when not known).
    #[getter]
    fn rotors<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        rotor_dicts(py, &self.inner)
    }
    /// N, the allocation u = N w² (rows u1..u4, columns rotors; docs/derivation.md §21).
    #[getter]
    fn allocation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix4(py, *self.inner.allocation().matrix())
    }
    /// N⁻¹.
    #[getter]
    fn allocation_inverse<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix4(py, *self.inner.allocation().inverse_matrix())
    }
    /// k: the largest thrust (N) and roll, pitch, yaw torques (N m) one rotor gives; Θ = k over
    /// mass and inertia.
    #[getter]
    fn allocation_scale(&self) -> [f64; 4] {
        self.inner.allocation().scale()
    }
    /// Each rotor's w² at hover with no torque.
    #[getter]
    fn hover_w2(&self) -> [f64; 4] {
        self.inner.hover_commands_w2()
    }
    /// Θ = [k1/m, k2/Ixx, k3/Iyy, k4/Izz] of the design model ([cT/m, cT d/Ixx, cT d/Iyy,
    /// cQ/Izz] for the plus layout; eq. 13).
    #[getter]
    fn theta(&self) -> [f64; 4] {
        self.inner.theta()
    }
    /// (θ_min, θ_max): the paper's ±20 % box on numerator and denominator.
    #[getter]
    fn theta_bounds(&self) -> ([f64; 4], [f64; 4]) {
        self.inner.theta_bounds()
    }

    /// Pickling (process pools, copy): the constructor's keyword arguments as plain floats,
    /// rebuilt through `copyreg.__newobj_ex__`, so that every pickle protocol works and the copy
    /// is validated like any new Vehicle (and equal to this one: the same inputs give the same
    /// bits).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<NewObjEx<'py>> {
        let py = slf.py();
        let v = slf.get().inner;
        let m = v.inertia();
        let inertia: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..3).map(|j| m[(i, j)]).collect())
            .collect();
        let kwargs = PyDict::new(py);
        kwargs.set_item("mass", v.mass())?;
        kwargs.set_item("inertia", inertia)?;
        match v.uniform() {
            Some(u) => {
                kwargs.set_item("ct", u.ct)?;
                kwargs.set_item("cq", u.cq)?;
                kwargs.set_item("arm", u.arm)?;
                kwargs.set_item("layout", u.layout.name())?;
                let (z, r) = common_plane(&v);
                kwargs.set_item("rotor_height", z)?;
                kwargs.set_item("rotor_radius", r)?;
            }
            None => kwargs.set_item("rotors", rotor_dicts(py, &v)?)?,
        }
        kwargs.set_item("g", v.g())?;
        let newobj = py.import("copyreg")?.getattr("__newobj_ex__")?;
        Ok((
            newobj,
            (slf.get_type().into_any(), PyTuple::empty(py), kwargs),
        ))
    }

    fn __repr__(&self) -> String {
        let v = &self.inner;
        let i = v.inertia();
        let (z, radius) = common_plane(v);
        let mut plane = String::new();
        if radius > 0.0 {
            plane += &format!(", rotor_radius={radius}");
        }
        if z != 0.0 {
            plane += &format!(", rotor_height={z}");
        }
        let rotors = match v.uniform() {
            Some(u) if u.layout == Layout::Plus => {
                format!("ct={}, cq={}, arm={}{plane}", u.ct, u.cq, u.arm)
            }
            Some(u) => format!(
                "ct={}, cq={}, arm={}, layout='{}'{plane}",
                u.ct,
                u.cq,
                u.arm,
                u.layout.name()
            ),
            None => {
                let each: Vec<String> = v
                    .rotors()
                    .iter()
                    .map(|r| {
                        let radius = match known(r.radius) {
                            Some(v) => format!("{v}"),
                            None => "None".to_string(),
                        };
                        format!(
                            "{{'x': {}, 'y': {}, 'z': {}, 'ccw': {}, 'ct': {}, 'cq': {}, 'radius': {radius}}}",
                            r.x,
                            r.y,
                            r.z,
                            if r.ccw { "True" } else { "False" },
                            r.ct,
                            r.cq
                        )
                    })
                    .collect();
                format!("rotors=[{}]", each.join(", "))
            }
        };
        format!(
            "Vehicle(mass={}, inertia=[[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]], {rotors}, g={})",
            v.mass(),
            i.m11,
            i.m12,
            i.m13,
            i.m21,
            i.m22,
            i.m23,
            i.m31,
            i.m32,
            i.m33,
            v.g()
        )
    }
}

/// A point mass rigidly fixed at a body-frame offset from the vehicle's centre of mass.
#[pyclass(module = "quadarc", name = "Payload", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyPayload {
    pub inner: arc_core::Payload,
}

#[pymethods]
impl PyPayload {
    #[new]
    #[pyo3(signature = (mass, offset = None))]
    fn new(mass: &Bound<'_, PyAny>, offset: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let mass = real(mass, "mass")?;
        let off = match offset {
            Some(o) if !o.is_none() => vector::<3>(o, "offset")?,
            _ => [0.0; 3],
        };
        let inner = arc_core::Payload::new(mass, off).map_err(param)?;
        // arc-core checks mass and offset one by one; the point mass's inertia m (|r|² I − r rᵀ)
        // must be finite too, or a plant carrying it has a NaN inertia (Plant.attach checks the
        // rest against its vehicle).
        if !inner.inertia().iter().all(|v| v.is_finite()) {
            return Err(ParameterError::new_err(format!(
                "offset: a payload of mass {mass:?} kg at offset {off:?} m has a non-finite inertia m |offset|²"
            )));
        }
        Ok(Self { inner })
    }
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass()
    }
    #[getter]
    fn offset(&self) -> [f64; 3] {
        self.inner.offset()
    }
    /// Pickling: `Payload(mass, offset)` with plain floats.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, PyAny>, (f64, [f64; 3])) {
        let p = slf.get().inner;
        (slf.get_type().into_any(), (p.mass(), p.offset()))
    }

    fn __repr__(&self) -> String {
        let o = self.inner.offset();
        format!(
            "Payload(mass={}, offset=({}, {}, {}))",
            self.inner.mass(),
            o[0],
            o[1],
            o[2]
        )
    }
}
