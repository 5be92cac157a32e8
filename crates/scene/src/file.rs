//! The TOML scene format as serde types: what a file may contain, before validation.
//!
//! These types mirror `docs/scene-format.md` one to one. Every table denies unknown keys, so a
//! misspelt key is an error at its line and column instead of a silently ignored setting. They
//! hold raw numbers; [`crate::load`] checks them (finite, in range) and builds the validated
//! [`crate::Scene`]. Optional keys are `Option`s so that the loader applies the documented
//! default in one place and can tell "absent" from "given".

use serde::Deserialize;

use crate::animation::{Interpolation, Wrap};
use crate::tonemap::ToneMap;

pub(crate) type V3 = Exactly<f64, 3>;

/// An array of exactly `N` elements. serde's `[T; N]` reads the first `N` elements of a longer
/// array and ignores the rest unchecked (even a negative kt or a string there), so a
/// `kt = [0.1, 0.1, 0.1, -5]` would load silently; this refuses it at the array.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Exactly<T, const N: usize>(pub [T; N]);

impl<T, const N: usize> std::ops::Deref for Exactly<T, N> {
    type Target = [T; N];
    fn deref(&self) -> &[T; N] {
        &self.0
    }
}

impl<'de, T: Deserialize<'de> + Copy + Default, const N: usize> Deserialize<'de> for Exactly<T, N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T, const N: usize>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Copy + Default, const N: usize> serde::de::Visitor<'de>
            for V<T, N>
        {
            type Value = Exactly<T, N>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "an array of exactly {N} elements")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Exactly<T, N>, A::Error> {
                let mut out = [T::default(); N];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                // Count what is left without interpreting it: any extra element is an error.
                let mut n = N;
                while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    n += 1;
                }
                if n > N {
                    return Err(serde::de::Error::invalid_length(n, &self));
                }
                Ok(Exactly(out))
            }
        }
        d.deserialize_seq(V::<T, N>(std::marker::PhantomData))
    }
}

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    #[serde(default)]
    pub scene: Option<MetaFile>,
    pub camera: CameraFile,
    #[serde(default)]
    pub render: Option<RenderFile>,
    #[serde(default)]
    pub medium: Option<MediumFile>,
    #[serde(default)]
    pub media: Vec<BoundedMediumFile>,
    #[serde(default)]
    pub lights: Vec<LightFile>,
    #[serde(default)]
    pub objects: Vec<ObjectFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MetaFile {
    pub name: Option<String>,
    pub description: Option<String>,
    pub duration: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraFile {
    pub position: V3,
    pub look_at: V3,
    pub up: Option<V3>,
    pub fov_y: Option<f64>,
    pub resolution: Option<Exactly<u32, 2>>,
    pub near: Option<f64>,
    pub far: Option<f64>,
    pub animation: Option<CameraAnimationFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraAnimationFile {
    pub position: Option<TrackFile<V3>>,
    pub look_at: Option<TrackFile<V3>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RenderFile {
    pub exposure: Option<f64>,
    pub tonemap: Option<ToneMap>,
}

/// Phase function names of the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum PhaseName {
    Isotropic,
    Rayleigh,
    #[serde(alias = "hg")]
    HenyeyGreenstein,
    #[serde(alias = "hazy-mie")]
    Hazy,
    #[serde(alias = "murky-mie")]
    Murky,
}

/// The global medium.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MediumFile {
    pub kt: V3,
    pub albedo: Option<V3>,
    pub phase: Option<PhaseName>,
    pub g: Option<f64>,
    pub ambient: Option<V3>,
    pub height_fog: Option<HeightFogFile>,
}

/// `height_fog = { base = h0, scale = H }`: the medium as an exponential height fog. Both keys
/// are required; they are options here so that the loader reports a missing one at its own key
/// path (`medium.height_fog.scale`).
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table { base = height, scale = scale height } (metres)"
)]
pub(crate) struct HeightFogFile {
    pub base: Option<f64>,
    pub scale: Option<f64>,
}

/// A bounded convex medium.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoundedMediumFile {
    pub name: Option<String>,
    pub kt: V3,
    pub albedo: Option<V3>,
    pub phase: Option<PhaseName>,
    pub g: Option<f64>,
    pub ambient: Option<V3>,
    pub height_fog: Option<HeightFogFile>,
    #[serde(rename = "box")]
    pub box_: Option<BoxMediumFile>,
    pub sphere: Option<SphereMediumFile>,
    pub mesh: Option<String>,
    pub translation: Option<V3>,
    pub rotation: Option<V3>,
    pub animation: Option<MediumAnimationFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoxMediumFile {
    pub min: V3,
    pub max: V3,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SphereMediumFile {
    pub center: Option<V3>,
    pub radius: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MediumAnimationFile {
    pub translation: Option<TrackFile<V3>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum LightType {
    #[default]
    Point,
    Spot,
    Directional,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LightFile {
    pub name: Option<String>,
    #[serde(rename = "type")]
    pub kind: Option<LightType>,
    /// Required for point and spot lights, refused for directional ones (checked by the
    /// loader, which reports a missing one as serde would).
    pub position: Option<V3>,
    /// As `position`.
    pub intensity: Option<V3>,
    /// Directional lights only (required there), W/m².
    pub irradiance: Option<V3>,
    /// The spot axis, or the travel direction of a directional light.
    pub direction: Option<V3>,
    pub cone_angle: Option<f64>,
    pub soft_edge: Option<f64>,
    pub cone_length: Option<f64>,
    pub cone_segments: Option<u32>,
    pub animation: Option<LightAnimationFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LightAnimationFile {
    pub position: Option<TrackFile<V3>>,
    pub intensity: Option<TrackFile<V3>>,
    pub irradiance: Option<TrackFile<V3>>,
    pub direction: Option<TrackFile<V3>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectFile {
    pub name: Option<String>,
    pub mesh: Option<String>,
    pub uv_sphere: Option<UvSphereFile>,
    #[serde(rename = "box")]
    pub box_: Option<BoxFile>,
    pub slab: Option<SlabFile>,
    pub cylinder: Option<CylinderFile>,
    pub pen: Option<PenFile>,
    pub torus: Option<TorusFile>,
    pub cone: Option<ConeFile>,
    pub translation: Option<V3>,
    pub rotation: Option<V3>,
    pub scale: Option<ScaleFile>,
    pub material: Option<MaterialFile>,
    pub casts_shadow: Option<bool>,
    pub visible: Option<bool>,
    pub animation: Option<ObjectAnimationFile>,
}

/// `scale = 2.0` or `scale = [1, 2, 1]`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum ScaleFile {
    Uniform(f64),
    PerAxis(V3),
}

impl<'de> Deserialize<'de> for ScaleFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = ScaleFile;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number or an array of 3 numbers")
            }
            fn visit_f64<E>(self, v: f64) -> Result<ScaleFile, E> {
                Ok(ScaleFile::Uniform(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<ScaleFile, E> {
                Ok(ScaleFile::Uniform(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<ScaleFile, E> {
                Ok(ScaleFile::Uniform(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<ScaleFile, A::Error> {
                V3::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
                    .map(ScaleFile::PerAxis)
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct UvSphereFile {
    pub radius: f64,
    pub segments: Option<u32>,
    pub rings: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoxFile {
    pub size: V3,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SlabFile {
    pub width: f64,
    pub depth: f64,
    pub thickness: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CylinderFile {
    pub radius: f64,
    pub height: f64,
    pub segments: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PenFile {
    pub radius: f64,
    pub body_length: f64,
    pub tip_length: f64,
    pub segments: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TorusFile {
    pub major_radius: f64,
    pub minor_radius: f64,
    pub major_segments: Option<u32>,
    pub minor_segments: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ConeFile {
    pub half_angle: f64,
    pub length: f64,
    pub segments: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MaterialFile {
    pub diffuse: Option<V3>,
    pub specular: Option<V3>,
    pub shininess: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectAnimationFile {
    pub translation: Option<TrackFile<V3>>,
    pub rotation: Option<TrackFile<V3>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TrackFile<T> {
    pub wrap: Option<Wrap>,
    pub interpolation: Option<Interpolation>,
    pub keys: Vec<KeyFile<T>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct KeyFile<T> {
    pub t: f64,
    pub value: T,
}
