//! HDR images and their files: the [`Image`] type shared by every renderer, linear OpenEXR
//! read/write, and PNG read/write.
//!
//! An [`Image`] holds linear, scene-referred radiance, one `[r, g, b]` triple of `f32` per pixel,
//! row-major from the top-left pixel, never clamped (the paper's own stated drawback was its
//! clamped 8-bit framebuffer, §6).
//!
//! Files:
//! * **OpenEXR** (`.exr`) is written and read as linear 32-bit float RGB, through the `image`
//!   crate's `exr` codec. Values round-trip bit for bit.
//! * **PNG** (`.png`) is display-referred 8-bit sRGB. Writing takes already tone-mapped, already
//!   sRGB-encoded bytes ([`write_png_srgb8`]); the tone-mapping curve belongs to the scene (its
//!   exposure and operator). Reading ([`Image::read`]) decodes the sRGB transfer function of
//!   IEC 61966-2-1 (`scene::tonemap::srgb_decode`) back to linear values in [0, 1]; it does
//!   not undo the tone mapping, so a PNG compares meaningfully only with another PNG.
//!
//! Which format a path means is decided by its extension (`exr` or `png`, case-insensitive);
//! anything else is an [`ImageError::UnknownFormat`].

use std::path::{Path, PathBuf};

/// Errors of image construction and image files. Each names the offending file or size.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The pixel buffer's length does not match `width × height`.
    #[error("image buffer holds {len} pixels, but {width}x{height} needs {}", width * height)]
    BufferSize {
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
        /// Pixels actually supplied.
        len: usize,
    },
    /// Width or height is zero.
    #[error("image size {width}x{height} is empty")]
    Empty {
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
    },
    /// Two images that must have the same size do not.
    #[error("image sizes differ: {a_width}x{a_height} against {b_width}x{b_height}")]
    SizeMismatch {
        /// Width of the first image.
        a_width: usize,
        /// Height of the first image.
        a_height: usize,
        /// Width of the second image.
        b_width: usize,
        /// Height of the second image.
        b_height: usize,
    },
    /// The path's extension is neither `exr` nor `png`.
    #[error("{}: unknown image format (use a .exr or .png file name)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// Reading or decoding the file failed.
    #[error("{}: cannot read image: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        error: ::image::ImageError,
    },
    /// Encoding or writing the file failed.
    #[error("{}: cannot write image: {error}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        error: ::image::ImageError,
    },
}

/// The two file formats an [`Image`] reads and writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileFormat {
    /// Linear 32-bit float OpenEXR.
    Exr,
    /// 8-bit sRGB PNG (display-referred).
    Png,
}

impl FileFormat {
    /// The format a path names by its extension (`.exr` or `.png`, case-insensitive).
    pub fn from_path(path: &Path) -> Result<FileFormat, ImageError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("exr") => Ok(FileFormat::Exr),
            Some("png") => Ok(FileFormat::Png),
            _ => Err(ImageError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// A linear HDR RGB image: `rgb[y * width + x]` is the pixel in column `x`, row `y`, row 0 at
/// the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Linear radiance per pixel, row-major from the top-left; length `width × height`.
    pub rgb: Vec<[f32; 3]>,
}

impl Image {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Image {
        Image {
            width,
            height,
            rgb: vec![[0.0; 3]; width * height],
        }
    }

    /// An image from its pixels, checked for size.
    pub fn from_pixels(
        width: usize,
        height: usize,
        rgb: Vec<[f32; 3]>,
    ) -> Result<Image, ImageError> {
        if width == 0 || height == 0 {
            return Err(ImageError::Empty { width, height });
        }
        if rgb.len() != width * height {
            return Err(ImageError::BufferSize {
                width,
                height,
                len: rgb.len(),
            });
        }
        Ok(Image { width, height, rgb })
    }

    /// The pixel at column `x`, row `y` (row 0 at the top). Panics if out of range, like slice
    /// indexing.
    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.rgb[y * self.width + x]
    }

    /// Sets the pixel at column `x`, row `y`.
    pub fn set(&mut self, x: usize, y: usize, value: [f32; 3]) {
        self.rgb[y * self.width + x] = value;
    }

    /// Reads an `.exr` (linear) or a `.png` (sRGB decoded to linear [0, 1]) file.
    pub fn read(path: &Path) -> Result<Image, ImageError> {
        let format = FileFormat::from_path(path)?;
        let read_err = |error| ImageError::Read {
            path: path.to_path_buf(),
            error,
        };
        let decoded = ::image::ImageReader::open(path)
            .map_err(|e| read_err(::image::ImageError::IoError(e)))?
            .with_guessed_format()
            .map_err(|e| read_err(::image::ImageError::IoError(e)))?
            .decode()
            .map_err(read_err)?;
        let (width, height) = (decoded.width() as usize, decoded.height() as usize);
        // `to_rgb32f` maps integer samples to [0, 1] without any transfer function.
        let buf = decoded.to_rgb32f();
        let rgb = buf
            .pixels()
            .map(|p| match format {
                FileFormat::Exr => p.0,
                FileFormat::Png => p.0.map(scene::tonemap::srgb_decode),
            })
            .collect();
        Image::from_pixels(width, height, rgb).map_err(|_| {
            read_err(::image::ImageError::Limits(
                ::image::error::LimitError::from_kind(
                    ::image::error::LimitErrorKind::DimensionError,
                ),
            ))
        })
    }

    /// Writes the image as linear 32-bit float OpenEXR.
    pub fn write_exr(&self, path: &Path) -> Result<(), ImageError> {
        let flat: Vec<f32> = self.rgb.iter().flatten().copied().collect();
        let buf = ::image::Rgb32FImage::from_raw(self.width as u32, self.height as u32, flat)
            .ok_or(ImageError::BufferSize {
                width: self.width,
                height: self.height,
                len: self.rgb.len(),
            })?;
        encode_and_write(
            path,
            &::image::DynamicImage::ImageRgb32F(buf),
            ::image::ImageFormat::OpenExr,
        )
    }

    /// Maps every pixel through `f` (e.g. exposure, tone mapping and sRGB encoding) into 8-bit
    /// RGB bytes, row-major, ready for [`write_png_srgb8`].
    pub fn to_rgb8(&self, f: impl Fn([f32; 3]) -> [u8; 3]) -> Vec<u8> {
        self.rgb.iter().flat_map(|&p| f(p)).collect()
    }
}

/// Writes 8-bit RGB bytes (`3 × width × height`, row-major from the top-left) as a PNG.
pub fn write_png_srgb8(
    path: &Path,
    width: usize,
    height: usize,
    bytes: &[u8],
) -> Result<(), ImageError> {
    let buf = ::image::RgbImage::from_raw(width as u32, height as u32, bytes.to_vec()).ok_or(
        ImageError::BufferSize {
            width,
            height,
            len: bytes.len() / 3,
        },
    )?;
    encode_and_write(
        path,
        &::image::DynamicImage::ImageRgb8(buf),
        ::image::ImageFormat::Png,
    )
}

/// Encodes in memory, then writes the whole file with one checked `write_all`. The image
/// crate's `save_with_format` writes through a `BufWriter` that it drops without a flush, so a
/// PNG under its 8 KiB buffer written to a full disk used to report success and leave an
/// empty file (issue 12).
fn encode_and_write(
    path: &Path,
    image: &::image::DynamicImage,
    format: ::image::ImageFormat,
) -> Result<(), ImageError> {
    let write_err = |error| ImageError::Write {
        path: path.to_path_buf(),
        error,
    };
    let mut bytes = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut bytes), format)
        .map_err(write_err)?;
    let io = |e: std::io::Error| write_err(::image::ImageError::IoError(e));
    let mut file = std::fs::File::create(path).map_err(io)?;
    std::io::Write::write_all(&mut file, &bytes).map_err(io)?;
    std::io::Write::flush(&mut file).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 12: a small PNG written to a full disk printed "wrote" and left a 0-byte file.
    /// Linux's /dev/full fails every write with ENOSPC, as a full disk does.
    #[test]
    fn a_full_disk_is_an_error_for_small_png_and_exr() {
        let full = Path::new("/dev/full");
        if !full.exists() {
            eprintln!("no /dev/full here; nothing to check");
            return;
        }
        let e = write_png_srgb8(full, 2, 2, &[7u8; 12]).unwrap_err();
        assert!(e.to_string().contains("/dev/full"), "{e}");
        let image = Image::from_pixels(2, 1, vec![[0.5; 3]; 2]).unwrap();
        assert!(image.write_exr(full).is_err());
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("crepuscular-cpu-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn exr_round_trips_exactly_including_hdr_values() {
        let mut img = Image::new(5, 3);
        for y in 0..3 {
            for x in 0..5 {
                img.set(
                    x,
                    y,
                    [x as f32 * 1e3, y as f32 * 0.125, 1e-6 + (x * y) as f32],
                );
            }
        }
        let path = temp_dir("exr").join("a.exr");
        img.write_exr(&path).unwrap();
        let back = Image::read(&path).unwrap();
        assert_eq!(back, img);
    }

    #[test]
    fn png_reads_back_as_linear_srgb_decoded() {
        let path = temp_dir("png").join("a.png");
        // Pixel values 0, 128 and 255 encoded.
        write_png_srgb8(&path, 3, 1, &[0, 0, 0, 128, 128, 128, 255, 255, 255]).unwrap();
        let back = Image::read(&path).unwrap();
        assert_eq!((back.width, back.height), (3, 1));
        assert_eq!(back.get(0, 0), [0.0; 3]);
        // 128/255 decodes to 0.2158605 (sRGB); f32 rounding bounds the difference.
        assert!((back.get(1, 0)[1] - 0.215_860_5).abs() < 1e-6);
        assert!((back.get(2, 0)[2] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_files_and_sizes_are_errors() {
        let dir = temp_dir("bad");
        assert!(matches!(
            Image::read(&dir.join("missing.exr")),
            Err(ImageError::Read { .. })
        ));
        let junk = dir.join("junk.png");
        std::fs::write(&junk, b"not a png").unwrap();
        let err = Image::read(&junk).unwrap_err();
        assert!(err.to_string().contains("junk.png"), "{err}");
        assert!(matches!(
            Image::read(&dir.join("a.tiff")),
            Err(ImageError::UnknownFormat { .. })
        ));
        assert!(matches!(
            Image::from_pixels(2, 2, vec![[0.0; 3]; 3]),
            Err(ImageError::BufferSize { len: 3, .. })
        ));
        assert!(matches!(
            Image::from_pixels(0, 2, vec![]),
            Err(ImageError::Empty { .. })
        ));
    }
}
