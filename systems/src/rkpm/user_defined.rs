//! `User Defined`: Peridigm `src/rkpm/Peridigm_UserDefinedRKPMKernel.cpp`, an RTC program of
//! `zeta` whose result is the variable `phi` (`phi = ` is prepended when the source does not
//! mention `phi`, and `phi` starts at 0).
use crate::function::{Function, FunctionError};

/// A compiled user kernel.
#[derive(Debug, Clone)]
pub struct UserKernel(Function);

impl UserKernel {
    /// Compiles `source` as upstream's `evaluateParserKernel` does.
    ///
    /// # Errors
    /// The source does not compile (Peridigm stops too: `addBody` fails).
    pub fn compile(source: &str) -> Result<UserKernel, FunctionError> {
        let body = if source.contains("phi") {
            source.to_string()
        } else {
            format!("phi = {source}")
        };
        // The function language returns `value`; the empty statement closes a last statement
        // written without its `;`.
        let program = format!("{body}\n;value = phi;");
        Function::compile(&program, &["zeta", "phi"]).map(UserKernel)
    }

    /// φ(ζ).
    pub fn phi(&self, zeta: f64) -> f64 {
        self.0.eval(&[zeta, 0.0])
    }
}
