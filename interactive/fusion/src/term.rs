//! The terms of semantic actions and their unification (a 3MG grammar is a
//! unification grammar: rule parameters and variables are unified, not assigned).

use serde::Serialize;

pub type VarId = u32;

/// Something in the scene an input can refer to.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Entity {
    Object(usize),
    Slot(usize),
}

#[derive(Clone, Debug, PartialEq)]
pub enum SemTerm {
    /// A variable: local to an alternative in the graph, global in a hypothesis.
    Var(VarId),
    /// A name written in the grammar: an object, `palette.L10`, `any human`, a word.
    Atom(String),
    /// A scene entity an input resolved to.
    Entity(Entity),
    /// A gesture or other symbol an input carried.
    Symbol(String),
    App(String, Vec<SemTerm>),
    /// `(a, b)`: a conjunction, as in published_sample.3mg's `Retval = (Props, pickup(TargObj))`.
    Conj(Vec<SemTerm>),
}

impl SemTerm {
    /// Every variable in the term, in order.
    pub fn vars(&self, out: &mut Vec<VarId>) {
        match self {
            SemTerm::Var(v) => out.push(*v),
            SemTerm::App(_, args) | SemTerm::Conj(args) => {
                for a in args {
                    a.vars(out);
                }
            }
            _ => {}
        }
    }

    /// The term with every variable moved by `base` (an alternative's variables placed in
    /// a hypothesis).
    pub fn offset(&self, base: VarId) -> SemTerm {
        match self {
            SemTerm::Var(v) => SemTerm::Var(v + base),
            SemTerm::App(n, args) => {
                SemTerm::App(n.clone(), args.iter().map(|a| a.offset(base)).collect())
            }
            SemTerm::Conj(args) => SemTerm::Conj(args.iter().map(|a| a.offset(base)).collect()),
            other => other.clone(),
        }
    }
}

/// The variable store of one hypothesis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bindings {
    slots: Vec<Option<SemTerm>>,
}

/// How deep a term may nest before unification gives up (terms come from grammars and
/// inputs; a cycle through the store must not loop).
const MAX_DEPTH: usize = 64;

impl Bindings {
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Adds `n` fresh variables and returns the first one's id.
    pub fn alloc(&mut self, n: u32) -> VarId {
        let base = self.slots.len() as VarId;
        self.slots.resize(self.slots.len() + n as usize, None);
        base
    }

    /// Follows bound variables to the term they stand for.
    pub fn walk<'a>(&'a self, mut t: &'a SemTerm) -> &'a SemTerm {
        for _ in 0..MAX_DEPTH {
            match t {
                SemTerm::Var(v) => match self.slots.get(*v as usize).and_then(|s| s.as_ref()) {
                    Some(next) => t = next,
                    None => return t,
                },
                _ => return t,
            }
        }
        t
    }

    /// The term with every bound variable replaced, recursively.
    pub fn resolve(&self, t: &SemTerm) -> SemTerm {
        self.resolve_depth(t, 0)
    }

    fn resolve_depth(&self, t: &SemTerm, depth: usize) -> SemTerm {
        let t = self.walk(t);
        if depth > MAX_DEPTH {
            return t.clone();
        }
        match t {
            SemTerm::App(n, args) => SemTerm::App(
                n.clone(),
                args.iter()
                    .map(|a| self.resolve_depth(a, depth + 1))
                    .collect(),
            ),
            SemTerm::Conj(args) => SemTerm::Conj(
                args.iter()
                    .map(|a| self.resolve_depth(a, depth + 1))
                    .collect(),
            ),
            other => other.clone(),
        }
    }

    pub fn bind(&mut self, v: VarId, t: SemTerm) {
        if let Some(s) = self.slots.get_mut(v as usize) {
            *s = Some(t);
        }
    }

    pub fn is_bound(&self, v: VarId) -> bool {
        !matches!(self.walk(&SemTerm::Var(v)), SemTerm::Var(_))
    }

    /// Unifies two terms; `false` (with the store possibly partly updated) when they
    /// cannot be made equal. Callers unify on a copy of the hypothesis.
    pub fn unify(&mut self, a: &SemTerm, b: &SemTerm) -> bool {
        self.unify_depth(a, b, 0)
    }

    fn unify_depth(&mut self, a: &SemTerm, b: &SemTerm, depth: usize) -> bool {
        if depth > MAX_DEPTH {
            return false;
        }
        let a = self.walk(a).clone();
        let b = self.walk(b).clone();
        match (&a, &b) {
            (SemTerm::Var(x), SemTerm::Var(y)) if x == y => true,
            (SemTerm::Var(x), other) | (other, SemTerm::Var(x)) => {
                if self.occurs(*x, other, 0) {
                    return false;
                }
                self.bind(*x, other.clone());
                true
            }
            (SemTerm::App(f, xs), SemTerm::App(g, ys)) => {
                f == g
                    && xs.len() == ys.len()
                    && xs
                        .iter()
                        .zip(ys)
                        .all(|(x, y)| self.unify_depth(x, y, depth + 1))
            }
            (SemTerm::Conj(xs), SemTerm::Conj(ys)) => {
                xs.len() == ys.len()
                    && xs
                        .iter()
                        .zip(ys)
                        .all(|(x, y)| self.unify_depth(x, y, depth + 1))
            }
            (x, y) => x == y,
        }
    }

    fn occurs(&self, v: VarId, t: &SemTerm, depth: usize) -> bool {
        if depth > MAX_DEPTH {
            return true;
        }
        match self.walk(t) {
            SemTerm::Var(w) => *w == v,
            SemTerm::App(_, args) | SemTerm::Conj(args) => {
                args.iter().any(|a| self.occurs(v, a, depth + 1))
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unifies_through_chains_and_compounds() {
        let mut b = Bindings::default();
        let base = b.alloc(3);
        let (x, y, z) = (base, base + 1, base + 2);
        assert!(b.unify(&SemTerm::Var(x), &SemTerm::Var(y)));
        assert!(b.unify(
            &SemTerm::Var(z),
            &SemTerm::App("pick".into(), vec![SemTerm::Var(x)])
        ));
        assert!(b.unify(&SemTerm::Var(y), &SemTerm::Entity(Entity::Object(3))));
        assert_eq!(
            b.resolve(&SemTerm::Var(z)),
            SemTerm::App("pick".into(), vec![SemTerm::Entity(Entity::Object(3))])
        );
        assert!(!b.unify(&SemTerm::Var(x), &SemTerm::Entity(Entity::Object(4))));
    }

    #[test]
    fn occurs_check_refuses_cycles() {
        let mut b = Bindings::default();
        let x = b.alloc(1);
        assert!(!b.unify(
            &SemTerm::Var(x),
            &SemTerm::App("f".into(), vec![SemTerm::Var(x)])
        ));
    }
}
