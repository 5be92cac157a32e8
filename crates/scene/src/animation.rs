//! Keyframe animation: tracks of (time, value) keys sampled at a time parameter.
//!
//! A [`Track`] holds keys at strictly increasing times t₀ < t₁ < … < tₙ (seconds). Sampling at
//! time t:
//!
//! 1. the wrap mode maps t into [t₀, tₙ]:
//!    * [`Wrap::Clamp`] (the default): t < t₀ holds the first value, t > tₙ the last;
//!    * [`Wrap::Loop`]: t ↦ t₀ + ((t − t₀) mod (tₙ − t₀)), so the track repeats with period
//!      tₙ − t₀ (make the last key equal the first for a seamless loop);
//!    * [`Wrap::PingPong`]: forward then backward, period 2 (tₙ − t₀);
//! 2. the interpolation between the two keys around t:
//!    * [`Interpolation::Linear`] (the default): v = vᵢ + s (vᵢ₊₁ − vᵢ), s = (t − tᵢ)/(tᵢ₊₁ − tᵢ);
//!    * [`Interpolation::Step`]: v = vᵢ, held until tᵢ₊₁.
//!
//! A track with one key is constant. A NaN time samples t₀; an infinite time samples the end it
//! points to under `Clamp` and t₀ under the periodic modes.
//!
//! Values are anything implementing [`Lerp`]: `f64`, [`glam::DVec3`] (positions, RGB
//! intensities, Euler angles in degrees).

use glam::DVec3;
use serde::Deserialize;

/// Linear interpolation between two values.
pub trait Lerp: Clone {
    /// `a + s (b − a)`, s in [0, 1].
    fn lerp(a: &Self, b: &Self, s: f64) -> Self;
}

impl Lerp for f64 {
    fn lerp(a: &Self, b: &Self, s: f64) -> Self {
        a + s * (b - a)
    }
}

impl Lerp for DVec3 {
    fn lerp(a: &Self, b: &Self, s: f64) -> Self {
        *a + s * (*b - *a)
    }
}

/// What a track does outside its key times. Scene files spell it `"clamp"`, `"loop"`,
/// `"ping-pong"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Wrap {
    /// Hold the first value before t₀ and the last after tₙ. The default.
    #[default]
    Clamp,
    /// Repeat with period tₙ − t₀.
    Loop,
    /// Play forward then backward, period 2 (tₙ − t₀).
    PingPong,
}

/// How values between two keys are found. Scene files spell it `"linear"`, `"step"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// Linear interpolation. The default.
    #[default]
    Linear,
    /// Hold each key's value until the next key.
    Step,
}

/// One keyframe.
#[derive(Debug, Clone, PartialEq)]
pub struct Key<T> {
    /// Time of the key, seconds.
    pub t: f64,
    /// Value at that time.
    pub value: T,
}

/// Why a list of keys cannot form a track.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// The track has no key.
    #[error("a track needs at least one key")]
    Empty,
    /// A key time is NaN or infinite.
    #[error("key {index}: time {t} is not finite")]
    NonFiniteTime {
        /// Index of the key.
        index: usize,
        /// Its time.
        t: f64,
    },
    /// Key times do not strictly increase.
    #[error("key {index}: time {t} is not after the previous key's time {previous}")]
    NotIncreasing {
        /// Index of the key.
        index: usize,
        /// Its time.
        t: f64,
        /// The previous key's time.
        previous: f64,
    },
}

/// A keyframe track: keys at strictly increasing times, a wrap mode and an interpolation.
#[derive(Debug, Clone, PartialEq)]
pub struct Track<T> {
    keys: Vec<Key<T>>,
    wrap: Wrap,
    interpolation: Interpolation,
}

impl<T: Lerp> Track<T> {
    /// A track from its keys; fails if there is no key or the times are not finite and strictly
    /// increasing.
    pub fn new(
        keys: Vec<Key<T>>,
        wrap: Wrap,
        interpolation: Interpolation,
    ) -> Result<Self, TrackError> {
        if keys.is_empty() {
            return Err(TrackError::Empty);
        }
        for (index, k) in keys.iter().enumerate() {
            if !k.t.is_finite() {
                return Err(TrackError::NonFiniteTime { index, t: k.t });
            }
            if index > 0 && k.t <= keys[index - 1].t {
                return Err(TrackError::NotIncreasing {
                    index,
                    t: k.t,
                    previous: keys[index - 1].t,
                });
            }
        }
        Ok(Track {
            keys,
            wrap,
            interpolation,
        })
    }

    /// A track holding one value forever.
    pub fn constant(value: T) -> Self {
        Track {
            keys: vec![Key { t: 0.0, value }],
            wrap: Wrap::Clamp,
            interpolation: Interpolation::Linear,
        }
    }

    /// The keys, in time order.
    pub fn keys(&self) -> &[Key<T>] {
        &self.keys
    }

    /// The wrap mode.
    pub fn wrap(&self) -> Wrap {
        self.wrap
    }

    /// The interpolation.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Time of the first key, seconds.
    pub fn start(&self) -> f64 {
        self.keys[0].t
    }

    /// Time of the last key, seconds.
    pub fn end(&self) -> f64 {
        self.keys[self.keys.len() - 1].t
    }

    /// Maps a time into [t₀, tₙ] according to the wrap mode.
    pub fn wrap_time(&self, t: f64) -> f64 {
        let (t0, tn) = (self.start(), self.end());
        let span = tn - t0;
        if t.is_nan() || span <= 0.0 {
            return t0;
        }
        match self.wrap {
            Wrap::Clamp => t.clamp(t0, tn),
            Wrap::Loop if t.is_finite() => t0 + (t - t0).rem_euclid(span),
            Wrap::PingPong if t.is_finite() => {
                let u = (t - t0).rem_euclid(2.0 * span);
                t0 + if u <= span { u } else { 2.0 * span - u }
            }
            _ => t0,
        }
    }

    /// The value at time `t` (seconds).
    pub fn sample(&self, t: f64) -> T {
        let t = self.wrap_time(t);
        let keys = &self.keys;
        // The first key strictly after t; keys[i - 1].t <= t < keys[i].t.
        let i = keys.partition_point(|k| k.t <= t);
        if i == 0 {
            return keys[0].value.clone();
        }
        if i == keys.len() {
            return keys[i - 1].value.clone();
        }
        let (a, b) = (&keys[i - 1], &keys[i]);
        match self.interpolation {
            Interpolation::Step => a.value.clone(),
            Interpolation::Linear => {
                let s = (t - a.t) / (b.t - a.t);
                T::lerp(&a.value, &b.value, s)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(wrap: Wrap, interpolation: Interpolation) -> Track<f64> {
        // Keys: (1, 10), (3, 30), (4, 0).
        Track::new(
            vec![
                Key {
                    t: 1.0,
                    value: 10.0,
                },
                Key {
                    t: 3.0,
                    value: 30.0,
                },
                Key { t: 4.0, value: 0.0 },
            ],
            wrap,
            interpolation,
        )
        .unwrap()
    }

    // Tolerances of 1e-12: the values are a few affine operations on numbers of order 10, so
    // double rounding is below 1e-13.
    #[test]
    fn linear_interpolation_between_keys() {
        let tr = track(Wrap::Clamp, Interpolation::Linear);
        assert!((tr.sample(1.0) - 10.0).abs() < 1e-12);
        assert!((tr.sample(2.0) - 20.0).abs() < 1e-12);
        assert!((tr.sample(2.5) - 25.0).abs() < 1e-12);
        assert!((tr.sample(3.0) - 30.0).abs() < 1e-12);
        assert!((tr.sample(3.25) - 22.5).abs() < 1e-12);
    }

    #[test]
    fn clamp_holds_the_ends() {
        let tr = track(Wrap::Clamp, Interpolation::Linear);
        assert_eq!(tr.sample(-5.0), 10.0);
        assert_eq!(tr.sample(100.0), 0.0);
        assert_eq!(tr.sample(f64::INFINITY), 0.0);
        assert_eq!(tr.sample(f64::NEG_INFINITY), 10.0);
        assert_eq!(tr.sample(f64::NAN), 10.0);
    }

    #[test]
    fn loop_repeats_with_the_span_as_period() {
        let tr = track(Wrap::Loop, Interpolation::Linear);
        // Period 3: t = 5 is t = 2, t = -1 is t = 2, t = 7.5 is t = 4.5 - 3 = 1.5.
        assert!((tr.sample(5.0) - 20.0).abs() < 1e-12);
        assert!((tr.sample(-1.0) - 20.0).abs() < 1e-12);
        assert!((tr.sample(7.5) - 15.0).abs() < 1e-12);
        // t = t0 + period lands on the first key again, not the last.
        assert!((tr.sample(4.0 + 3.0) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn ping_pong_runs_back() {
        let tr = track(Wrap::PingPong, Interpolation::Linear);
        // Span 3: t = 6 is 5 past t0 = 1, i.e. 2 back from the end t = 4: t = 2.
        assert!((tr.sample(6.0) - 20.0).abs() < 1e-12);
        // t = 4.5 is 0.5 back from the end: t = 3.5, halfway from 30 to 0.
        assert!((tr.sample(4.5) - 15.0).abs() < 1e-12);
        // t = 7 is back to the start.
        assert!((tr.sample(7.0) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn step_holds_each_key() {
        let tr = track(Wrap::Clamp, Interpolation::Step);
        assert_eq!(tr.sample(2.9), 10.0);
        assert_eq!(tr.sample(3.0), 30.0);
        assert_eq!(tr.sample(3.99), 30.0);
    }

    #[test]
    fn vector_tracks_interpolate_per_component() {
        let tr = Track::new(
            vec![
                Key {
                    t: 0.0,
                    value: DVec3::new(0.0, 0.0, 0.0),
                },
                Key {
                    t: 2.0,
                    value: DVec3::new(2.0, -4.0, 8.0),
                },
            ],
            Wrap::Clamp,
            Interpolation::Linear,
        )
        .unwrap();
        assert!((tr.sample(0.5) - DVec3::new(0.5, -1.0, 2.0)).length() < 1e-12);
    }

    #[test]
    fn bad_keys_are_rejected() {
        assert_eq!(
            Track::<f64>::new(vec![], Wrap::Clamp, Interpolation::Linear),
            Err(TrackError::Empty)
        );
        let e = Track::new(
            vec![Key { t: 1.0, value: 0.0 }, Key { t: 1.0, value: 1.0 }],
            Wrap::Clamp,
            Interpolation::Linear,
        );
        assert!(matches!(e, Err(TrackError::NotIncreasing { index: 1, .. })));
        let e = Track::new(
            vec![Key {
                t: f64::NAN,
                value: 0.0,
            }],
            Wrap::Loop,
            Interpolation::Linear,
        );
        assert!(matches!(e, Err(TrackError::NonFiniteTime { index: 0, .. })));
    }

    #[test]
    fn single_key_is_constant() {
        let tr = Track::new(
            vec![Key { t: 2.0, value: 7.0 }],
            Wrap::Loop,
            Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(tr.sample(-3.0), 7.0);
        assert_eq!(tr.sample(9.0), 7.0);
    }
}
