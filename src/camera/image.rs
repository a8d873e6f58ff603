//! The picture: RGB8, row-major, three bytes a pixel; a drawing target for the HUD's crate
//! (embedded-graphics); and its PNG encoding (bytes only: writing files is the caller's job).

use std::convert::Infallible;

use embedded_graphics::Pixel as DrawnPixel;
use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, RgbColor, Size};

/// An RGB8 image, `width × height × 3` bytes, row after row from the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Image {
    /// A black image.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            data: vec![0; width as usize * height as usize * 3],
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The bytes, RGB, row-major.
    pub fn as_bytes(&self) -> &[u8] {
        &self.data
    }

    pub fn into_bytes(self) -> Vec<u8> {
        self.data
    }

    /// The pixel at column `x`, row `y` (None outside the image).
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        (x < self.width && y < self.height).then(|| {
            let i = self.offset(x, y);
            [self.data[i], self.data[i + 1], self.data[i + 2]]
        })
    }

    /// Every pixel with its column and row.
    pub fn pixels(&self) -> impl Iterator<Item = (u32, u32, [u8; 3])> + '_ {
        let w = self.width.max(1);
        self.data
            .chunks_exact(3)
            .enumerate()
            .map(move |(i, c)| (i as u32 % w, i as u32 / w, [c[0], c[1], c[2]]))
    }

    /// Makes the image `width × height`, keeping its buffer when the size is unchanged.
    pub(crate) fn resize(&mut self, width: u32, height: u32) {
        if (self.width, self.height) != (width, height) {
            *self = Image::new(width, height);
        }
    }

    /// One row's bytes, mutable.
    pub(crate) fn row_mut(&mut self, y: u32) -> &mut [u8] {
        let stride = self.width as usize * 3;
        let start = y as usize * stride;
        &mut self.data[start..start + stride]
    }

    pub(crate) fn set(&mut self, x: u32, y: u32, rgb: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = self.offset(x, y);
            self.data[i..i + 3].copy_from_slice(&rgb);
        }
    }

    /// Adds `amount` of white (grey: it keeps every colour's R − B; see `palette`).
    pub(crate) fn brighten(&mut self, x: u32, y: u32, amount: f32) {
        if x < self.width && y < self.height {
            let i = self.offset(x, y);
            for c in &mut self.data[i..i + 3] {
                *c = (f32::from(*c) + amount).clamp(0.0, 255.0) as u8;
            }
        }
    }

    fn offset(&self, x: u32, y: u32) -> usize {
        (y as usize * self.width as usize + x as usize) * 3
    }

    /// The image as a PNG file's bytes (RGB, 8 bits, fast compression). Deterministic: the
    /// same image gives the same bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&self.data)?;
        writer.finish()?;
        Ok(out)
    }
}

impl OriginDimensions for Image {
    fn size(&self) -> Size {
        Size::new(self.width, self.height)
    }
}

impl DrawTarget for Image {
    type Color = Rgb888;
    type Error = Infallible;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Infallible>
    where
        I: IntoIterator<Item = DrawnPixel<Rgb888>>,
    {
        for DrawnPixel(p, c) in pixels {
            if p.x >= 0 && p.y >= 0 {
                self.set(p.x as u32, p.y as u32, [c.r(), c.g(), c.b()]);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trips_the_pixels() {
        let mut image = Image::new(6, 4);
        image.set(0, 0, [255, 0, 0]);
        image.set(5, 3, [1, 2, 3]);
        image.set(9, 9, [7, 7, 7]); // outside: ignored
        image.brighten(5, 3, 300.0);
        assert_eq!(image.pixel(5, 3), Some([255, 255, 255]));
        let bytes = image.to_png().unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes.clone()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (6, 4));
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(&buf[..info.buffer_size()], image.as_bytes());
        assert_eq!(image.to_png().unwrap(), bytes);
        let (x, y, rgb) = image.pixels().nth(23).unwrap();
        assert_eq!((x, y, rgb), (5, 3, [255, 255, 255]));
    }
}
