//! Loading a user material routine (an Abaqus-style `UMAT`) from a shared library at run time,
//! and calling it with Fortran's by-reference argument list.
//!
//! DLR's Peridigm fork (PeriHub/Peridigm) links the routine at build time: its top-level
//! `CMakeLists.txt` finds `libabaqus.so` in `USER_LIBRARY_DIRS` and links it into the
//! executable; `src/materials/user_material_interface_correspondence.cxx` calls
//! `UMATINT` (`src/materials/umats/CFortranInterface.f`, `BIND(C, NAME="UMATINT")`), which
//! turns the material name into a `CHARACTER*80` and calls the Fortran `SUBROUTINE UMAT(…)`
//! with the Abaqus argument list. This build loads the library when the deck is read
//! (`libloading`) and calls the Fortran routine `UMAT` directly, under the name a Fortran
//! compiler on Unix gives it: `umat_` (gfortran and ifort lower-case it and append one
//! underscore). A routine written in C defines `void umat_(double *stress, …)`.
//!
//! Every argument is a pointer (Fortran passes by reference); integers are Fortran's default
//! `INTEGER` (32 bits); `CMNAME` is a blank-padded `CHARACTER*80`, whose length follows the
//! 38 arguments as the hidden `size_t` argument gfortran expects (a C routine that does not
//! declare it never sees it).
use std::ffi::c_char;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The symbol this build looks up: Fortran's `SUBROUTINE UMAT` as compiled on Unix.
pub const UMAT_SYMBOL: &str = "umat_";

/// Length of `CMNAME` (Abaqus and the fork's `CHARACTER*80 MATERIALNAME`).
pub const CMNAME_LEN: usize = 80;

/// The Abaqus `UMAT` argument list, by reference, plus the hidden length of `CMNAME`.
pub type UmatFn = unsafe extern "C" fn(
    stress: *mut f64,
    statev: *mut f64,
    ddsdde: *mut f64,
    sse: *mut f64,
    spd: *mut f64,
    scd: *mut f64,
    rpl: *mut f64,
    ddsddt: *mut f64,
    drplde: *mut f64,
    drpldt: *mut f64,
    stran: *mut f64,
    dstran: *mut f64,
    time: *mut f64,
    dtime: *mut f64,
    temp: *mut f64,
    dtemp: *mut f64,
    predef: *mut f64,
    dpred: *mut f64,
    cmname: *mut c_char,
    ndi: *mut i32,
    nshr: *mut i32,
    ntens: *mut i32,
    nstatv: *mut i32,
    props: *mut f64,
    nprops: *mut i32,
    coords: *mut f64,
    drot: *mut f64,
    pnewdt: *mut f64,
    celent: *mut f64,
    dfgrd0: *mut f64,
    dfgrd1: *mut f64,
    noel: *mut i32,
    npt: *mut i32,
    layer: *mut i32,
    kspt: *mut i32,
    kstep: *mut i32,
    kinc: *mut i32,
    cmname_len: usize,
);

/// A loaded user routine. The library stays loaded for the rest of the process (a routine
/// may keep state of its own between calls, as Abaqus routines do with `SAVE`).
pub struct UserRoutine {
    /// The library as named in the deck or environment.
    pub path: PathBuf,
    /// The symbol found in it.
    pub symbol: &'static str,
    func: UmatFn,
    _library: libloading::Library,
}

impl std::fmt::Debug for UserRoutine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "UserRoutine({} in {})", self.symbol, self.path.display())
    }
}

impl PartialEq for UserRoutine {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self, other)
    }
}

/// The arguments of one call, owned by the caller; the routine writes into them.
#[derive(Debug, Clone, PartialEq)]
pub struct UmatArgs {
    /// `STRESS(NTENS)`.
    pub stress: [f64; 6],
    /// `STATEV(NSTATV)` (at least one element, so the pointer is valid when NSTATV = 0).
    pub statev: Vec<f64>,
    /// `DDSDDE(NTENS, NTENS)`.
    pub ddsdde: [f64; 36],
    /// `SSE`, `SPD`, `SCD`, `RPL`.
    pub energies: [f64; 4],
    /// `DDSDDT(NTENS)`.
    pub ddsddt: [f64; 6],
    /// `DRPLDE(NTENS)`.
    pub drplde: [f64; 6],
    /// `DRPLDT`.
    pub drpldt: f64,
    /// `STRAN(NTENS)`.
    pub stran: [f64; 6],
    /// `DSTRAN(NTENS)`.
    pub dstran: [f64; 6],
    /// `TIME(2)`.
    pub time: [f64; 2],
    /// `DTIME`.
    pub dtime: f64,
    /// `TEMP`.
    pub temp: f64,
    /// `DTEMP`.
    pub dtemp: f64,
    /// `PREDEF(1)`, `DPRED(1)`.
    pub predef: [f64; 2],
    /// `CMNAME`, blank padded.
    pub cmname: [u8; CMNAME_LEN],
    /// `NDI`, `NSHR`, `NTENS`.
    pub ndi_nshr_ntens: [i32; 3],
    /// `PROPS(NPROPS)`.
    pub props: Vec<f64>,
    /// `COORDS(3)`.
    pub coords: [f64; 3],
    /// `DROT(3,3)`.
    pub drot: [f64; 9],
    /// `PNEWDT`.
    pub pnewdt: f64,
    /// `CELENT`.
    pub celent: f64,
    /// `DFGRD0(3,3)`.
    pub dfgrd0: [f64; 9],
    /// `DFGRD1(3,3)`.
    pub dfgrd1: [f64; 9],
    /// `NOEL`.
    pub noel: i32,
    /// `NPT`, `LAYER`, `KSPT`.
    pub npt_layer_kspt: [i32; 3],
    /// `KSTEP` (declared `JSTEP(4)` by Abaqus' template, so four entries).
    pub kstep: [i32; 4],
    /// `KINC`.
    pub kinc: i32,
}

/// `name` blank padded (or cut) to `CHARACTER*80`.
pub fn fortran_name(name: &str) -> [u8; CMNAME_LEN] {
    let mut out = [b' '; CMNAME_LEN];
    for (o, b) in out.iter_mut().zip(name.bytes()) {
        *o = b;
    }
    out
}

impl UserRoutine {
    /// Calls the routine once with `a`.
    pub fn call(&self, a: &mut UmatArgs) {
        let nstatv = a.statev.len() as i32;
        if a.statev.is_empty() {
            // NSTATV = 0 still passes a valid pointer; the routine must not touch it.
            a.statev.push(0.0);
        }
        let mut nstatv = nstatv;
        let mut nprops = a.props.len() as i32;
        let [sse, spd, scd, rpl] = &mut a.energies;
        let [ndi, nshr, ntens] = &mut a.ndi_nshr_ntens;
        let [npt, layer, kspt] = &mut a.npt_layer_kspt;
        let [predef, dpred] = &mut a.predef;
        // SAFETY: every pointer refers to a live, writable buffer of the length the Abaqus
        // interface declares for NTENS ≤ 6, NSTATV = statev.len() and NPROPS = props.len();
        // the routine was resolved under the UMAT symbol. What the routine itself does is
        // the user's code, as with Peridigm's link-time UMAT.
        unsafe {
            (self.func)(
                a.stress.as_mut_ptr(),
                a.statev.as_mut_ptr(),
                a.ddsdde.as_mut_ptr(),
                sse,
                spd,
                scd,
                rpl,
                a.ddsddt.as_mut_ptr(),
                a.drplde.as_mut_ptr(),
                &mut a.drpldt,
                a.stran.as_mut_ptr(),
                a.dstran.as_mut_ptr(),
                a.time.as_mut_ptr(),
                &mut a.dtime,
                &mut a.temp,
                &mut a.dtemp,
                predef,
                dpred,
                a.cmname.as_mut_ptr().cast::<c_char>(),
                ndi,
                nshr,
                ntens,
                &mut nstatv,
                a.props.as_mut_ptr(),
                &mut nprops,
                a.coords.as_mut_ptr(),
                a.drot.as_mut_ptr(),
                &mut a.pnewdt,
                &mut a.celent,
                a.dfgrd0.as_mut_ptr(),
                a.dfgrd1.as_mut_ptr(),
                &mut a.noel,
                npt,
                layer,
                kspt,
                a.kstep.as_mut_ptr(),
                &mut a.kinc,
                CMNAME_LEN,
            );
        }
        a.statev.truncate(nstatv.max(0) as usize);
    }
}

/// Libraries already loaded in this process, by the path they were named with: a deck read
/// twice (tests, restarts) shares one copy, so a routine's own saved state is not duplicated.
static LOADED: Mutex<Vec<&'static UserRoutine>> = Mutex::new(Vec::new());

/// Loads `path` (a path with a `/` is a file, relative to the current directory; a bare
/// name is searched for by the system's loader, as `dlopen` does) and resolves
/// [`UMAT_SYMBOL`].
///
/// # Errors
/// The library cannot be loaded, or does not define the symbol; the message names both.
pub fn load(path: &Path) -> Result<&'static UserRoutine, String> {
    let mut loaded = LOADED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(r) = loaded.iter().find(|r| r.path == path) {
        return Ok(r);
    }
    // A bare file name would make dlopen search the system paths only; a file that exists
    // here is meant, as for mesh files.
    let open = if path.components().count() == 1 && path.exists() {
        Path::new(".").join(path)
    } else {
        path.to_path_buf()
    };
    // SAFETY: loading a library runs its initialisers; the user asked for this library to
    // be run, as Peridigm runs the routine it was linked with.
    let library = unsafe { libloading::Library::new(&open) }.map_err(|e| {
        format!(
            "cannot load the user material library {}: {e}",
            path.display()
        )
    })?;
    // SAFETY: the symbol is declared with the Abaqus UMAT signature (module docs).
    let func: UmatFn = unsafe {
        *library.get::<UmatFn>(UMAT_SYMBOL.as_bytes()).map_err(|e| {
            format!(
                "the user material library {} does not define the routine `{UMAT_SYMBOL}` \
                     (Fortran `SUBROUTINE UMAT`, or a C function `void {UMAT_SYMBOL}(…)`): {e}",
                path.display()
            )
        })?
    };
    let routine: &'static UserRoutine = Box::leak(Box::new(UserRoutine {
        path: path.to_path_buf(),
        symbol: UMAT_SYMBOL,
        func,
        _library: library,
    }));
    loaded.push(routine);
    Ok(routine)
}
