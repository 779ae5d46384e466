//! The estimator state `theta = [z_hat (n) | a_hat (R n) | b_hat (R)]` of a
//! [`crate::discrete::DiscreteController`] as a `Copy` value of fixed
//! capacity: save it by copying, restore it through
//! [`DiscreteController::check_state`](crate::discrete::DiscreteController::check_state),
//! and, with the `serde` feature, serialize it (no allocation: `theta` is
//! written as the sequence of its `n + R n + R` used numbers).
//!
//! The capacity `L` is a const generic, so a controller's state is a plain
//! array on a microcontroller: `State<f32, { state_len(4, 9) }>` for the
//! paper's controller.

use crate::controller::Estimates;
use crate::error::CoreError;
use crate::real::Real;

/// `n + R n + R`: the length of `theta` for `n` states and `R` rules.
pub const fn state_len(n: usize, rules: usize) -> usize {
    n + rules * n + rules
}

/// [`state_len`], or `None` where it overflows.
pub fn checked_state_len(n: usize, rules: usize) -> Option<usize> {
    n.checked_add(rules.checked_mul(n)?)?.checked_add(rules)
}

/// The estimates of a controller with `n` states and `r` rules, stored in
/// the first [`state_len`]`(n, r)` of `L` numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<T, const L: usize> {
    n: usize,
    r: usize,
    theta: [T; L],
}

impl<T: Real, const L: usize> State<T, L> {
    /// A state from its three parts: `n = z_hat.len()`, `R = b_hat.len()`,
    /// `a_hat` rule-major `R x n`; all finite, and `state_len(n, R) <= L`.
    pub fn new(z_hat: &[T], a_hat: &[T], b_hat: &[T]) -> Result<Self, CoreError> {
        let (n, r) = (z_hat.len(), b_hat.len());
        if n == 0 || r == 0 {
            return Err(CoreError::Dimension {
                what: "state: n and R must be >= 1",
                got: n.min(r),
            });
        }
        if Some(a_hat.len()) != r.checked_mul(n) {
            return Err(CoreError::Length {
                what: "state: a_hat (R x n)",
                expected: r.saturating_mul(n),
                got: a_hat.len(),
            });
        }
        // the three slices exist, so their total length fits a usize
        let len = z_hat.len() + a_hat.len() + b_hat.len();
        if len > L {
            return Err(CoreError::Length {
                what: "state capacity L",
                expected: len,
                got: L,
            });
        }
        let parts = z_hat.iter().chain(a_hat).chain(b_hat);
        if parts.clone().any(|x| !x.is_finite()) {
            return Err(CoreError::Value {
                what: "state: estimates must be finite",
            });
        }
        let mut theta = [T::ZERO; L];
        for (t, x) in theta.iter_mut().zip(parts) {
            *t = *x;
        }
        Ok(State { n, r, theta })
    }

    /// `(n, R)`.
    pub fn dims(&self) -> (usize, usize) {
        (self.n, self.r)
    }

    /// The used part of `theta`, `[z_hat | a_hat | b_hat]`.
    pub fn theta(&self) -> &[T] {
        self.theta
            .get(..state_len(self.n, self.r))
            .unwrap_or(&self.theta)
    }

    /// The used part of `theta`, mutable.
    pub fn theta_mut(&mut self) -> &mut [T] {
        let len = state_len(self.n, self.r).min(L);
        let (used, _) = self.theta.split_at_mut(len);
        used
    }

    /// `z_hat`, `a_hat` and `b_hat`, borrowed.
    pub fn estimates(&self) -> Estimates<'_, T> {
        let theta = self.theta();
        let (z_hat, rest) = theta.split_at(self.n.min(theta.len()));
        let (a_hat, rest) = rest.split_at(self.r.saturating_mul(self.n).min(rest.len()));
        let (b_hat, c_hat) = rest.split_at(self.r.min(rest.len()));
        Estimates {
            z_hat,
            a_hat,
            b_hat,
            c_hat,
        }
    }
}

#[cfg(feature = "serde")]
mod serde_impl {
    use super::{checked_state_len, State};
    use crate::real::Real;
    use core::fmt;
    use core::marker::PhantomData;
    use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
    use serde::ser::{Serialize, SerializeStruct, Serializer};

    impl<T: Real + Serialize, const L: usize> Serialize for State<T, L> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut st = s.serialize_struct("State", 3)?;
            st.serialize_field("n", &self.n)?;
            st.serialize_field("r", &self.r)?;
            st.serialize_field("theta", self.theta())?;
            st.end()
        }
    }

    #[derive(serde::Deserialize)]
    #[serde(field_identifier, rename_all = "lowercase")]
    enum Field {
        N,
        R,
        Theta,
    }

    /// `theta` read into a fixed array: at most `L` numbers; returns how
    /// many were read.
    struct Theta<T, const L: usize>([T; L], usize);

    impl<'de, T: Real + Deserialize<'de>, const L: usize> Deserialize<'de> for Theta<T, L> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V<T, const L: usize>(PhantomData<T>);
            impl<'de, T: Real + Deserialize<'de>, const L: usize> Visitor<'de> for V<T, L> {
                type Value = Theta<T, L>;
                fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                    write!(f, "a sequence of at most {L} numbers")
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                    let mut out = [T::ZERO; L];
                    let mut k = 0;
                    while let Some(x) = seq.next_element::<T>()? {
                        let slot = out
                            .get_mut(k)
                            .ok_or_else(|| de::Error::invalid_length(k + 1, &self))?;
                        *slot = x;
                        k += 1;
                    }
                    Ok(Theta(out, k))
                }
            }
            d.deserialize_seq(V::<T, L>(PhantomData))
        }
    }

    impl<'de, T: Real + Deserialize<'de>, const L: usize> Deserialize<'de> for State<T, L> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V<T, const L: usize>(PhantomData<T>);
            impl<'de, T: Real + Deserialize<'de>, const L: usize> Visitor<'de> for V<T, L> {
                type Value = State<T, L>;
                fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                    f.write_str("a State { n, r, theta }")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                    let (mut n, mut r, mut theta) = (None, None, None);
                    while let Some(key) = map.next_key::<Field>()? {
                        match key {
                            Field::N => n = Some(map.next_value::<usize>()?),
                            Field::R => r = Some(map.next_value::<usize>()?),
                            Field::Theta => theta = Some(map.next_value::<Theta<T, L>>()?),
                        }
                    }
                    let n = n.ok_or_else(|| de::Error::missing_field("n"))?;
                    let r = r.ok_or_else(|| de::Error::missing_field("r"))?;
                    let Theta(theta, len) =
                        theta.ok_or_else(|| de::Error::missing_field("theta"))?;
                    finish(n, r, theta, len)
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                    let n = seq
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                    let r = seq
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                    let Theta(theta, len) = seq
                        .next_element::<Theta<T, L>>()?
                        .ok_or_else(|| de::Error::invalid_length(2, &self))?;
                    finish(n, r, theta, len)
                }
            }
            const FIELDS: &[&str] = &["n", "r", "theta"];
            fn finish<T: Real, E: de::Error, const L: usize>(
                n: usize,
                r: usize,
                theta: [T; L],
                len: usize,
            ) -> Result<State<T, L>, E> {
                if n == 0 || r == 0 || checked_state_len(n, r) != Some(len) {
                    return Err(E::custom(format_args!(
                        "theta has {len} numbers; n = {n} and r = {r} need n + r n + r"
                    )));
                }
                if theta.iter().any(|x| !x.is_finite()) {
                    return Err(E::custom("theta: estimates must be finite"));
                }
                Ok(State { n, r, theta })
            }
            d.deserialize_struct("State", FIELDS, V::<T, L>(PhantomData))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_is_its_parts_and_checks_them() {
        let s = State::<f64, 12>::new(&[1.0, 2.0], &[3.0, 4.0, 5.0, 6.0], &[7.0, 8.0]).unwrap();
        assert_eq!(s.dims(), (2, 2));
        assert_eq!(s.theta(), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        let e = s.estimates();
        assert_eq!(
            (e.z_hat, e.a_hat, e.b_hat),
            (&[1.0, 2.0][..], &[3.0, 4.0, 5.0, 6.0][..], &[7.0, 8.0][..])
        );
        let copy = s; // Copy: a saved state
        assert_eq!(copy, s);
        assert!(State::<f64, 7>::new(&[1.0, 2.0], &[3.0, 4.0, 5.0, 6.0], &[7.0, 8.0]).is_err());
        assert!(State::<f64, 12>::new(&[1.0, 2.0], &[3.0, 4.0, 5.0], &[7.0, 8.0]).is_err());
        assert!(
            State::<f64, 12>::new(&[1.0, f64::NAN], &[3.0, 4.0, 5.0, 6.0], &[7.0, 8.0]).is_err()
        );
        assert!(State::<f32, 12>::new(&[], &[], &[1.0]).is_err());
        assert_eq!(state_len(4, 9), 49);
        assert_eq!(checked_state_len(4, 9), Some(49));
        assert_eq!(checked_state_len(2, usize::MAX / 2), None);
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_round_trip_and_bad_input() {
        let s = State::<f32, 16>::new(&[1.5, -2.0], &[0.25, 4.0, 5.0, 6.0], &[7.0, 8.0]).unwrap();
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(
            json,
            r#"{"n":2,"r":2,"theta":[1.5,-2.0,0.25,4.0,5.0,6.0,7.0,8.0]}"#
        );
        let back: State<f32, 16> = serde_json::from_str(&json).unwrap();
        assert_eq!(back, s);
        // a smaller capacity that still fits is fine; one that does not is an error
        let small: State<f32, 8> = serde_json::from_str(&json).unwrap();
        assert_eq!(small.theta(), s.theta());
        assert!(serde_json::from_str::<State<f32, 7>>(&json).is_err());
        for bad in [
            r#"{"n":2,"r":2,"theta":[1,2,3]}"#,
            r#"{"n":0,"r":2,"theta":[]}"#,
            r#"{"n":2,"theta":[1,2,3,4,5,6,7,8]}"#,
            r#"{"n":2,"r":2,"theta":[1,2,3,4,5,6,7,8],"x":1}"#,
            r#"{"n":2,"r":9223372036854775807,"theta":[1,2,3,4,5,6,7,8]}"#,
        ] {
            assert!(
                serde_json::from_str::<State<f32, 16>>(bad).is_err(),
                "{bad}"
            );
        }
    }
}
