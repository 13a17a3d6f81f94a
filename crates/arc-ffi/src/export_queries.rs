//! Exported: the size, alignment and version queries, the QBall2 and the default
//! configuration.

use super::*;

/// The ABI version this library implements (`ARC_FFI_ABI_VERSION`); compare it with the header's.
#[no_mangle]
pub extern "C" fn arc_ffi_abi_version() -> u32 {
    ARC_FFI_ABI_VERSION
}

/// Bytes of memory an `ArcController` needs.
#[no_mangle]
pub extern "C" fn arc_controller_size() -> usize {
    size_of::<Slot<ctl::ArcController>>()
}

/// Alignment (bytes) the memory of an `ArcController` needs.
#[no_mangle]
pub extern "C" fn arc_controller_align() -> usize {
    align_of::<Slot<ctl::ArcController>>()
}

/// Bytes of memory an `ArcPlant` needs.
#[no_mangle]
pub extern "C" fn arc_plant_size() -> usize {
    size_of::<Slot<Plant>>()
}

/// Alignment (bytes) the memory of an `ArcPlant` needs.
#[no_mangle]
pub extern "C" fn arc_plant_align() -> usize {
    align_of::<Slot<Plant>>()
}

/// Bytes of memory an `ArcReferenceGenerator` needs.
#[no_mangle]
pub extern "C" fn arc_reference_size() -> usize {
    size_of::<Slot<ReferenceGenerator>>()
}

/// Alignment (bytes) the memory of an `ArcReferenceGenerator` needs.
#[no_mangle]
pub extern "C" fn arc_reference_align() -> usize {
    align_of::<Slot<ReferenceGenerator>>()
}

/// The QBall2 of the paper (m = 1.73 kg, Ixx = Iyy = 0.3, Izz = 0.4 kg m², cT = 12 N,
/// cQ = 0.4 N m, d = 0.2 m, g = 9.81 m/s²) into `*out`.
///
/// # Safety
/// `out` is null or points at a writable `ArcVehicle`.
#[no_mangle]
pub unsafe extern "C" fn arc_vehicle_qball2(out: *mut ArcVehicle) -> i32 {
    code((|| {
        check(out.cast_const())?;
        // SAFETY: checked non-null and aligned; writable by the caller's contract.
        unsafe { out.write(ArcVehicle::from_core(&Vehicle::qball2())) };
        Ok(ARC_OK)
    })())
}

/// The default configuration for the nominal `vehicle`: Table I gains, the outer PID of the
/// triple-pole rule, the ±20 % parameter box and nominal initial estimates. `ARC_ERR_INVALID`
/// if the vehicle is (non-finite or non-positive values, inertia not symmetric positive
/// definite).
///
/// # Safety
/// `vehicle` is null or readable, `out` null or writable.
#[no_mangle]
pub unsafe extern "C" fn arc_config_default(
    vehicle: *const ArcVehicle,
    out: *mut ArcConfig,
) -> i32 {
    // SAFETY: the caller's contract.
    code((|| unsafe {
        let v = read_in(vehicle)?.to_core()?;
        check(out.cast_const())?;
        out.write(ArcConfig::from_core(&ctl::ArcConfig::for_vehicle(&v)));
        Ok(ARC_OK)
    })())
}
