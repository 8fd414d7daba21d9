//! The interface contract as data: what build.rs generates from `modelDescription/*.xml`.

/// An FMI 2.0 variable type (the index of its value-reference table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real (FMI 3.0 Float64).
    Real = 0,
    /// fmi2Integer (FMI 3.0 Int32).
    Integer = 1,
    /// fmi2Boolean.
    Boolean = 2,
    /// fmi2String.
    String = 3,
}

/// A variable's causality (modelDescription.xml).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// causality="parameter".
    Parameter,
    /// causality="calculatedParameter".
    CalculatedParameter,
    /// causality="input".
    Input,
    /// causality="output".
    Output,
    /// causality="local".
    Local,
    /// causality="independent" (time).
    Independent,
}

/// A variable's variability (modelDescription.xml).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// variability="constant".
    Constant,
    /// variability="fixed".
    Fixed,
    /// variability="tunable".
    Tunable,
    /// variability="discrete".
    Discrete,
    /// variability="continuous".
    Continuous,
}

/// A variable's initial attribute (modelDescription.xml).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// initial="exact".
    Exact,
    /// initial="approx".
    Approx,
    /// initial="calculated".
    Calculated,
    /// No initial attribute given.
    Unset,
}

/// A variable's start value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// A Real start value.
    Real(f64),
    /// An Integer start value.
    Integer(i32),
    /// A Boolean start value.
    Boolean(bool),
    /// A String start value.
    String(&'static str),
}

/// One ScalarVariable and the code that serves it (`handler`).
#[derive(Debug)]
pub struct VarDesc<H: 'static> {
    /// The variable's name.
    pub name: &'static str,
    /// Its value reference.
    pub vr: u32,
    /// Its type.
    pub ty: VarType,
    /// Its causality.
    pub causality: Causality,
    /// Its variability.
    pub variability: Variability,
    /// Its initial attribute.
    pub initial: Initial,
    /// Its start value, if any.
    pub start: Option<Start>,
    /// The slave's code that serves it (the slave's `Var`).
    pub handler: H,
}

/// One FMU's model description.
#[derive(Debug)]
pub struct ModelInfo<H: 'static> {
    /// The FMU's GUID (FMI 3.0 instantiationToken).
    pub guid: &'static str,
    /// The modelIdentifier.
    pub model_identifier: &'static str,
    /// Every variable, in the description's order.
    pub variables: &'static [VarDesc<H>],
    /// Per base type: (value reference, index into `variables`), sorted by value reference.
    pub index: [&'static [(u32, usize)]; 4],
}

impl<H: Copy> ModelInfo<H> {
    /// The variable of type `ty` with value reference `vr`, if any.
    pub fn find(&self, ty: VarType, vr: u32) -> Option<&'static VarDesc<H>> {
        let idx = self.index[ty as usize];
        idx.binary_search_by_key(&vr, |e| e.0).ok().map(|i| &self.variables[idx[i].1])
    }
}

/// `const` string equality (for the compile-time resolution of variable names).
pub const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Index of `name` in a list of names, at compile time.
pub const fn position(names: &[&str], name: &str) -> Option<usize> {
    let mut i = 0;
    while i < names.len() {
        if str_eq(names[i], name) {
            return Some(i);
        }
        i += 1;
    }
    None
}

/// Parses "PREFIX\[i\]" or "PREFIX\[i,j\]" (1-based) at compile time.
pub const fn indices(name: &str, prefix: &str) -> Option<(usize, usize)> {
    let (n, p) = (name.as_bytes(), prefix.as_bytes());
    if n.len() < p.len() + 3 {
        return None;
    }
    let mut i = 0;
    while i < p.len() {
        if n[i] != p[i] {
            return None;
        }
        i += 1;
    }
    if n[i] != b'[' || n[n.len() - 1] != b']' {
        return None;
    }
    i += 1;
    let mut first = 0usize;
    let mut second = 0usize;
    let mut in_second = false;
    let mut digits = 0;
    while i < n.len() - 1 {
        let c = n[i];
        if c == b',' {
            if in_second || digits == 0 {
                return None;
            }
            in_second = true;
            digits = 0;
        } else if c >= b'0' && c <= b'9' {
            let d = (c - b'0') as usize;
            if in_second {
                second = second * 10 + d
            } else {
                first = first * 10 + d
            }
            digits += 1;
        } else {
            return None;
        }
        i += 1;
    }
    if digits == 0 || first == 0 || (in_second && second == 0) {
        return None;
    }
    Some((first, second))
}

/// One FMI 3.0 variable (scalar or array) and the FMI 2.0 scalars it stands for, generated by
/// build.rs from the same `modelDescription/*.xml` as the FMI 2.0 tables.
#[derive(Debug)]
pub struct Var3 {
    /// The variable's name.
    pub name: &'static str,
    /// FMI 3.0 value reference (unique over all types).
    pub vr: u32,
    /// FMI 3.0 type: "Float64", "Int32", "Enumeration" (read and written as Int64) or "Boolean".
    pub ty3: &'static str,
    /// The FMI 2.0 base type of the elements.
    pub ty: VarType,
    /// FMI 2.0 value references of the elements, row-major (one for a scalar, none for time).
    pub elements: &'static [u32],
    /// The independent variable `time`.
    pub independent: bool,
}
