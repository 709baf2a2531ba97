//! Diagnostic: decode a GIF written by `skillchain render` and save frame N (composited) as a PNG.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example gif_frame -- in.gif N out.png
use plotters::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&args[1]).unwrap()).unwrap();
    let (w, h) = (dec.width() as usize, dec.height() as usize);
    let n: usize = args[2].parse().unwrap();
    let mut canvas = vec![0u8; w * h * 4];
    let mut i = 0;
    while let Some(f) = dec.read_next_frame().unwrap() {
        for y in 0..f.height as usize {
            for x in 0..f.width as usize {
                let s = (y * f.width as usize + x) * 4;
                if f.buffer[s + 3] > 0 {
                    let d = ((y + f.top as usize) * w + x + f.left as usize) * 4;
                    canvas[d..d + 4].copy_from_slice(&f.buffer[s..s + 4]);
                }
            }
        }
        if i == n {
            break;
        }
        i += 1;
    }
    let root = BitMapBackend::new(&args[3], (w as u32, h as u32)).into_drawing_area();
    for y in 0..h {
        for x in 0..w {
            let p = &canvas[(y * w + x) * 4..];
            root.draw_pixel((x as i32, y as i32), &RGBColor(p[0], p[1], p[2])).unwrap();
        }
    }
    root.present().unwrap();
    println!("frame {i} of {}x{}", w, h);
}
