//! Instances in caller memory: the tagged slot an `*_init` function writes, the pointer checks
//! and the result-code plumbing.

use super::*;

/// What an `*_init` function writes into the caller's block: a tag, then the value.
#[repr(C)]
pub(crate) struct Slot<T> {
    pub(crate) magic: u64,
    pub(crate) value: T,
}

pub(crate) const MAGIC_CONTROLLER: u64 = u64::from_le_bytes(*b"arc-ctl1");
pub(crate) const MAGIC_PLANT: u64 = u64::from_le_bytes(*b"arc-plt1");
pub(crate) const MAGIC_REFERENCE: u64 = u64::from_le_bytes(*b"arc-ref1");
pub(crate) const MAGIC_ESTIMATOR: u64 = u64::from_le_bytes(*b"arc-est1");

/// Bytes of static storage that always hold an `ArcController` of this ABI version (at least
/// `arc_controller_size()`), for firmware that sizes its memory at compile time.
pub const ARC_CONTROLLER_STORAGE: usize = 2048;
/// Bytes of static storage that always hold an `ArcPlant`.
pub const ARC_PLANT_STORAGE: usize = 1024;
/// Bytes of static storage that always hold an `ArcReferenceGenerator`.
pub const ARC_REFERENCE_STORAGE: usize = 8192;
/// Bytes of static storage that always hold an `ArcEstimator`.
pub const ARC_ESTIMATOR_STORAGE: usize = 4096;
/// An alignment that suits every instance (a multiple of each `*_align()`).
pub const ARC_STORAGE_ALIGN: usize = 16;

// Checked on every target this crate is built for (host, Cortex-A9, bare metal).
const _: () = assert!(
    size_of::<Slot<ctl::ArcController>>() <= ARC_CONTROLLER_STORAGE
        && size_of::<Slot<Plant>>() <= ARC_PLANT_STORAGE
        && size_of::<Slot<ReferenceGenerator>>() <= ARC_REFERENCE_STORAGE
        && size_of::<Slot<TranslationalEstimator>>() <= ARC_ESTIMATOR_STORAGE
        && ARC_STORAGE_ALIGN % align_of::<Slot<ctl::ArcController>>() == 0
        && ARC_STORAGE_ALIGN % align_of::<Slot<Plant>>() == 0
        && ARC_STORAGE_ALIGN % align_of::<Slot<ReferenceGenerator>>() == 0
        && ARC_STORAGE_ALIGN % align_of::<Slot<TranslationalEstimator>>() == 0
);

pub(crate) type Res<T> = Result<T, i32>;

pub(crate) fn code(r: Res<i32>) -> i32 {
    r.unwrap_or_else(|e| e)
}

/// Non-null and aligned for `T`.
pub(crate) fn check<T>(p: *const T) -> Res<()> {
    if p.is_null() {
        Err(ARC_ERR_NULL)
    } else if !p.is_aligned() {
        Err(ARC_ERR_MISALIGNED)
    } else {
        Ok(())
    }
}

/// Copy an input struct in.
///
/// # Safety
/// `p` is null or points at a readable `T`.
pub(crate) unsafe fn read_in<T: Copy>(p: *const T) -> Res<T> {
    check(p)?;
    // SAFETY: non-null and aligned; the caller promises it is readable.
    Ok(unsafe { p.read() })
}

/// # Safety
/// `mem` is null or points at `size` writable bytes.
pub(crate) unsafe fn init_slot<T, H>(
    mem: *mut c_void,
    size: usize,
    magic: u64,
    value: Res<T>,
    out: *mut *mut H,
) -> Res<i32> {
    let p = mem.cast::<Slot<T>>();
    check(p.cast_const())?;
    check(out.cast_const())?;
    if size < size_of::<Slot<T>>() {
        return Err(ARC_ERR_TOO_SMALL);
    }
    match value {
        Ok(value) => {
            // SAFETY: non-null, aligned and large enough; the caller promises it is writable.
            unsafe {
                p.write(Slot { magic, value });
                out.write(p.cast::<H>());
            }
            Ok(ARC_OK)
        }
        Err(e) => {
            // A block that held an instance no longer does.
            // SAFETY: as above; only the tag is written.
            unsafe { core::ptr::addr_of_mut!((*p).magic).write(0) };
            Err(e)
        }
    }
}

/// The instance behind a handle.
///
/// # Safety
/// `h` is null or points at memory at least as large as `Slot<T>` that the caller owns; if it
/// carries the tag it was written by `init_slot` and is not used concurrently.
pub(crate) unsafe fn slot<'a, T, H>(h: *mut H, magic: u64) -> Res<&'a mut T> {
    let p = h.cast::<Slot<T>>();
    check(p.cast_const())?;
    // SAFETY: non-null and aligned; the tag is a plain integer.
    let tag = unsafe { core::ptr::addr_of!((*p).magic).read() };
    if tag != magic {
        return Err(ARC_ERR_NOT_INITIALIZED);
    }
    // SAFETY: the tag says `init_slot` wrote a `T` here.
    Ok(unsafe { &mut (*p).value })
}
