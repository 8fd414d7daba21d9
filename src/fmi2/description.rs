//! The interface contract as data: what build.rs generates from `modelDescription/*.xml`.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real = 0,
    Integer = 1,
    Boolean = 2,
    String = 3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
    Unset,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

/// One ScalarVariable and the code that serves it (`handler`).
#[derive(Debug)]
pub struct VarDesc<H: 'static> {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Initial,
    pub start: Option<Start>,
    pub handler: H,
}

/// One FMU's model description.
#[derive(Debug)]
pub struct ModelInfo<H: 'static> {
    pub guid: &'static str,
    pub model_identifier: &'static str,
    pub variables: &'static [VarDesc<H>],
    /// Per base type: (value reference, index into `variables`), sorted by value reference.
    pub index: [&'static [(u32, usize)]; 4],
}

impl<H: Copy> ModelInfo<H> {
    pub fn find(&self, ty: VarType, vr: u32) -> Option<&'static VarDesc<H>> {
        let idx = self.index[ty as usize];
        idx.binary_search_by_key(&vr, |e| e.0).ok().map(|i| &self.variables[idx[i].1])
    }

    /// The attributes that decide where the variable may be set.
    pub fn meta(&self, ty: VarType, vr: u32) -> Option<super::slave::VarMeta> {
        self.find(ty, vr).map(|d| super::slave::VarMeta {
            name: d.name,
            causality: d.causality,
            variability: d.variability,
            initial: d.initial,
        })
    }

    /// The code that serves the variable, or an fmi2Error naming the unknown value reference.
    pub fn handler(&self, ty: VarType, vr: u32) -> super::slave::Result<H> {
        self.find(ty, vr)
            .map(|d| d.handler)
            .ok_or_else(|| super::slave::Fmi2Error::error(format!("unknown {ty:?} value reference {vr}")))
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

/// Parses "PREFIX[i]" or "PREFIX[i,j]" (1-based) at compile time.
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
