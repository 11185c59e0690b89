//! TEMPORARY shim until the function language lands: constants only.
#[derive(Debug, Clone)]
pub struct Function {
    v: f64,
    src: String,
}
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionError {
    pub message: String,
    pub line: usize,
    pub col: usize,
}
impl std::fmt::Display for FunctionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}, col {}: {}", self.line, self.col, self.message)
    }
}
impl std::error::Error for FunctionError {}
impl Function {
    pub fn compile(source: &str, _variables: &[&str]) -> Result<Function, FunctionError> {
        let s = source
            .trim()
            .trim_start_matches("value")
            .trim()
            .trim_start_matches('=')
            .trim()
            .trim_end_matches(';')
            .trim();
        s.parse::<f64>()
            .map(|v| Function {
                v,
                src: source.into(),
            })
            .map_err(|_| FunctionError {
                message: "shim".into(),
                line: 1,
                col: 1,
            })
    }
    pub fn eval(&self, _args: &[f64]) -> f64 {
        self.v
    }
    pub fn constant_value(&self) -> Option<f64> {
        Some(self.v)
    }
    pub fn uses(&self, _name: &str) -> bool {
        false
    }
    pub fn source(&self) -> &str {
        &self.src
    }
}
