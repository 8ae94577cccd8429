//! Reading values out of clause arguments: quantities with units checked, vectors, names.

use robotc_diagnostics::{registry as codes, Diagnostic, Span};
use robotc_syntax::ast::{Arg, Expr, ExprKind, Ident};
use robotc_units::{unit, Dimension, UNITS};

pub struct Values<'d> {
    pub diags: &'d mut Vec<Diagnostic>,
}

impl Values<'_> {
    fn unit_of(&mut self, u: &Ident) -> Option<&'static robotc_units::Unit> {
        match unit(&u.name) {
            Some(x) => Some(x),
            None => {
                let hint = closest_unit(&u.name);
                self.diags.push(
                    Diagnostic::error(codes::UNKNOWN_UNIT, format!("unknown unit `{}`", u.name), u.span)
                        .with_primary_message("not a unit")
                        .with_help(match hint {
                            Some(h) => format!("did you mean `{h}`?"),
                            None => "known units: mm, cm, m, deg, rad, g, kg, N, Nm, s, ms, mm/s, m/s, deg/s, rad/s".into(),
                        }),
                );
                None
            }
        }
    }

    /// A single quantity of the given dimension, in SI.
    pub fn quantity(&mut self, e: &Expr, dim: Dimension, what: &str) -> Option<f64> {
        match &e.kind {
            ExprKind::Number { value, unit: u } => {
                self.scale(*value, u.as_ref(), None, e.span, dim, what)
            }
            _ => {
                self.diags.push(
                    Diagnostic::error(
                        codes::WRONG_SHAPE,
                        format!("{what} must be {}", dim.describe()),
                        e.span,
                    )
                    .with_primary_message("expected a single value with a unit")
                    .with_help(format!("write it like `10 {}`", dim.example_unit())),
                );
                None
            }
        }
    }

    fn scale(
        &mut self,
        value: f64,
        own: Option<&Ident>,
        outer: Option<&Ident>,
        span: Span,
        dim: Dimension,
        what: &str,
    ) -> Option<f64> {
        let u = own.or(outer);
        match u {
            None if dim == Dimension::Scalar => Some(value),
            None => {
                self.diags.push(
                    Diagnostic::error(codes::MISSING_UNIT, format!("{what} needs a unit"), span)
                        .with_primary_message(format!("{} without a unit", value))
                        .with_help(format!(
                            "write `{} {}`; robotc never guesses units",
                            value,
                            dim.example_unit()
                        )),
                );
                None
            }
            Some(u) => {
                let unit = self.unit_of(u)?;
                if unit.dimension != dim {
                    self.diags.push(
                        Diagnostic::error(
                            codes::WRONG_DIMENSION,
                            format!(
                                "expected {}{}, but `{}` is a unit of {}",
                                dim.describe(),
                                if what == dim.describe() {
                                    String::new()
                                } else {
                                    format!(" for {what}")
                                },
                                u.name,
                                unit.dimension.name()
                            ),
                            u.span,
                        )
                        .with_primary_message(format!("a unit of {}", unit.dimension.name()))
                        .with_label(
                            span,
                            if what == dim.describe() {
                                "given here".to_string()
                            } else {
                                format!("{what} is given here")
                            },
                        )
                        .with_help(if dim == Dimension::Scalar {
                            "remove the unit".to_string()
                        } else {
                            format!(
                                "use a unit of {} such as `{}`",
                                dim.name(),
                                dim.example_unit()
                            )
                        }),
                    );
                    return None;
                }
                Some(value * unit.to_si)
            }
        }
    }

    /// `[x, y, z] unit` (or each component with its own unit), in SI.
    pub fn vec3(&mut self, e: &Expr, dim: Dimension, what: &str) -> Option<[f64; 3]> {
        self.vector::<3>(e, dim, what, "[x, y, z]")
    }

    /// `[min, max] unit` (a range such as a gripper's stroke), in SI.
    pub fn pair(&mut self, e: &Expr, dim: Dimension, what: &str) -> Option<[f64; 2]> {
        self.vector::<2>(e, dim, what, "[min, max]")
    }

    /// A vector of `N` components written `shape` (`[x, y, z]`), in SI.
    fn vector<const N: usize>(
        &mut self,
        e: &Expr,
        dim: Dimension,
        what: &str,
        shape: &str,
    ) -> Option<[f64; N]> {
        let v = self.components(e, dim, what, shape, Some(N))?;
        v.try_into().ok()
    }

    /// `[a, b, …] unit` of any length (joint values), in SI.
    pub fn list(&mut self, e: &Expr, dim: Dimension, what: &str) -> Option<Vec<f64>> {
        self.components(e, dim, what, "[a, b, …]", None)
    }

    /// The components of a vector written `shape`, `n` of them when given, in SI.
    fn components(
        &mut self,
        e: &Expr,
        dim: Dimension,
        what: &str,
        shape: &str,
        n: Option<usize>,
    ) -> Option<Vec<f64>> {
        let ExprKind::List { items, unit: outer } = &e.kind else {
            self.diags.push(
                Diagnostic::error(
                    codes::WRONG_SHAPE,
                    format!("{what} must be a vector `{shape} {}`", dim.example_unit()),
                    e.span,
                )
                .with_primary_message("not a vector"),
            );
            return None;
        };
        if let Some(n) = n.filter(|n| *n != items.len()) {
            self.diags.push(
                Diagnostic::error(
                    codes::WRONG_SHAPE,
                    format!("{what} needs {n} components, found {}", items.len()),
                    e.span,
                )
                .with_primary_message(format!("expected `{shape}`")),
            );
            return None;
        }
        if let Some(u) = outer {
            // Check the unit once, so a wrong unit gives one diagnostic, not three.
            let unit = self.unit_of(u)?;
            if unit.dimension != dim {
                return self
                    .scale(0.0, Some(u), None, e.span, dim, what)
                    .map(|_| vec![0.0; items.len()]);
            }
        }
        let mut out = vec![0.0; items.len()];
        let mut ok = true;
        for (i, item) in items.iter().enumerate() {
            match &item.kind {
                ExprKind::Number { value, unit } => {
                    match self.scale(*value, unit.as_ref(), outer.as_ref(), item.span, dim, what) {
                        Some(v) => out[i] = v,
                        None => {
                            ok = false;
                            if outer.is_none() {
                                // The first missing unit explains the rest.
                                return None;
                            }
                        }
                    }
                }
                _ => {
                    self.diags.push(
                        Diagnostic::error(
                            codes::WRONG_SHAPE,
                            format!("{what} components must be numbers"),
                            item.span,
                        )
                        .with_primary_message("not a number"),
                    );
                    return None;
                }
            }
        }
        ok.then_some(out)
    }

    /// A count (grid rows): a whole number from 1.
    pub fn count(&mut self, e: &Expr, what: &str) -> Option<usize> {
        self.whole(e, what, 1)
    }

    /// An index (an I/O signal number): a whole number from 0.
    pub fn index(&mut self, e: &Expr, what: &str) -> Option<usize> {
        self.whole(e, what, 0)
    }

    fn whole(&mut self, e: &Expr, what: &str, min: usize) -> Option<usize> {
        let v = self.quantity(e, Dimension::Scalar, what)?;
        if v.fract() != 0.0 || !(min as f64..=10_000.0).contains(&v) {
            self.diags.push(
                Diagnostic::error(
                    codes::OUT_OF_RANGE,
                    format!("{what} must be a whole number from {min} to 10000"),
                    e.span,
                )
                .with_primary_message(format!("{v} is not allowed here")),
            );
            return None;
        }
        Some(v as usize)
    }
}

/// The unit a misspelling most likely meant (the rule of `robotc_diagnostics::suggest`:
/// `mn` is `mm`, not `m`).
pub fn closest_unit(word: &str) -> Option<&'static str> {
    robotc_diagnostics::did_you_mean(word, UNITS.iter().map(|u| u.name))
}

/// A single-name path argument (`top`, `at`, `block1`).
pub fn word(a: &Arg) -> Option<&Ident> {
    match a {
        Arg::Expr(Expr {
            kind: ExprKind::Path(p),
            ..
        }) if p.len() == 1 => Some(&p[0]),
        _ => None,
    }
}

pub fn is_word(a: &Arg, w: &str) -> bool {
    match a {
        Arg::In(_) => w == "in",
        _ => word(a).is_some_and(|i| i.name == w),
    }
}

pub fn expr(a: &Arg) -> Option<&Expr> {
    match a {
        Arg::Expr(e) => Some(e),
        _ => None,
    }
}
