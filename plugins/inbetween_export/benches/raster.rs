//! Export speed: rasterising a walk-cycle frame, PNG and GIF end to end, a 1,000-shape frame at
//! 1920x1080, and the two GIF quantisers side by side (with their error, printed once).
//!
//! `cargo bench -p inbetween_export --bench raster`. Everything runs on one thread.

#![allow(missing_docs)]

use std::hint::black_box;
use std::io::Cursor;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use bevy_math::{Affine2, Vec2};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use inbetween_export::*;

const WALK_FRAMES: u32 = 24;

fn quad(transform: Affine2, size: Vec2, fill: [f32; 4]) -> DrawShape {
    let h = size * 0.5;
    DrawShape {
        outline: [
            Vec2::new(-h.x, -h.y),
            Vec2::new(h.x, -h.y),
            Vec2::new(h.x, h.y),
            Vec2::new(-h.x, h.y),
        ]
        .into_iter()
        .map(|p| transform.transform_point2(p))
        .collect(),
        fill,
        texture: None,
    }
}

fn ellipse(transform: Affine2, radii: Vec2, fill: [f32; 4]) -> DrawShape {
    DrawShape {
        outline: (0..64)
            .map(|i| {
                let a = i as f32 / 64.0 * std::f32::consts::TAU;
                transform.transform_point2(radii * Vec2::new(a.cos(), a.sin()))
            })
            .collect(),
        fill,
        texture: None,
    }
}

/// A limb hanging from `hip`, swung by `angle`: its centre is half its length down.
fn limb(hip: Vec2, angle: f32, size: Vec2, fill: [f32; 4]) -> DrawShape {
    let t = Affine2::from_translation(hip)
        * Affine2::from_angle(angle)
        * Affine2::from_translation(Vec2::new(0.0, -size.y * 0.5));
    quad(t, size, fill)
}

/// A walk cycle like the bundled example: 13 shapes, the shadow and a cloud translucent.
fn walk_cycle(frame: u32) -> FrameScene {
    let phase = frame as f32 / WALK_FRAMES as f32 * std::f32::consts::TAU;
    let swing = phase.sin() * 0.5;
    let bob = (2.0 * phase).cos().abs() * 6.0;
    let skin = [0.96, 0.8, 0.69, 1.0];
    let shirt = [0.2, 0.4, 0.8, 1.0];
    let trousers = [0.25, 0.25, 0.3, 1.0];
    let hip = Vec2::new(0.0, -20.0 + bob);
    let shoulder = Vec2::new(0.0, 60.0 + bob);
    let shapes = vec![
        quad(
            Affine2::from_translation(Vec2::new(0.0, -180.0)),
            Vec2::new(600.0, 80.0),
            [0.45, 0.7, 0.35, 1.0],
        ),
        ellipse(
            Affine2::from_translation(Vec2::new(120.0, 180.0)),
            Vec2::new(70.0, 30.0),
            [1.0, 1.0, 1.0, 0.6],
        ),
        ellipse(
            Affine2::from_translation(Vec2::new(0.0, -140.0)),
            Vec2::new(60.0 - bob, 10.0),
            [0.0, 0.0, 0.0, 0.3],
        ),
        limb(hip, -swing, Vec2::new(22.0, 110.0), [0.2, 0.2, 0.25, 1.0]),
        limb(
            shoulder,
            swing,
            Vec2::new(16.0, 90.0),
            [0.85, 0.7, 0.6, 1.0],
        ),
        quad(
            Affine2::from_translation(Vec2::new(0.0, 20.0 + bob)),
            Vec2::new(50.0, 90.0),
            shirt,
        ),
        limb(hip, swing, Vec2::new(22.0, 110.0), trousers),
        quad(
            Affine2::from_translation(
                hip + Vec2::from_angle(swing - std::f32::consts::FRAC_PI_2) * 110.0,
            ),
            Vec2::new(34.0, 12.0),
            [0.1, 0.1, 0.1, 1.0],
        ),
        limb(shoulder, -swing, Vec2::new(16.0, 90.0), skin),
        ellipse(
            Affine2::from_translation(Vec2::new(0.0, 95.0 + bob)),
            Vec2::new(26.0, 28.0),
            skin,
        ),
        ellipse(
            Affine2::from_translation(Vec2::new(10.0, 100.0 + bob)),
            Vec2::new(3.0, 4.0),
            [0.1, 0.1, 0.1, 1.0],
        ),
        quad(
            Affine2::from_translation(Vec2::new(0.0, 122.0 + bob)) * Affine2::from_angle(0.1),
            Vec2::new(56.0, 12.0),
            [0.8, 0.2, 0.2, 1.0],
        ),
        ellipse(
            Affine2::from_translation(Vec2::new(-200.0, 150.0)),
            Vec2::new(40.0, 40.0),
            [1.0, 0.85, 0.2, 0.9],
        ),
    ];
    FrameScene {
        view: ViewRect::from_center_size(Vec2::ZERO, Vec2::splat(500.0)),
        page_color: [0.93, 0.95, 1.0, 1.0],
        shapes,
    }
}

/// 1,000 shapes scattered over a 1920 x 1080 page: a mix of ellipses and rotated quads, every
/// fourth translucent.
fn many_shapes(frame: u32) -> FrameScene {
    let mut state = 0x2545_f491_u32;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state as f32 / u32::MAX as f32
    };
    let shapes = (0..1000)
        .map(|i| {
            let pos = Vec2::new(next() * 1920.0 - 960.0, next() * 1080.0 - 540.0)
                + Vec2::X * frame as f32;
            let size = Vec2::new(10.0 + next() * 70.0, 10.0 + next() * 70.0);
            let alpha = if i % 4 == 0 { 0.5 } else { 1.0 };
            let fill = [next(), next(), next(), alpha];
            let t = Affine2::from_translation(pos) * Affine2::from_angle(next() * 3.0);
            if i % 2 == 0 {
                ellipse(t, size * 0.5, fill)
            } else {
                quad(t, size, fill)
            }
        })
        .collect();
    FrameScene {
        view: ViewRect::from_center_size(Vec2::ZERO, Vec2::new(1920.0, 1080.0)),
        page_color: [1.0, 1.0, 1.0, 1.0],
        shapes,
    }
}

fn bench_raster(c: &mut Criterion) {
    let options = RenderOptions::new(512, 512);
    let mut rasterizer = Rasterizer::new(options).expect("valid size");
    let mut frame = RgbaFrame::new(512, 512);
    let scenes: Vec<FrameScene> = (0..WALK_FRAMES).map(walk_cycle).collect();
    let mut group = c.benchmark_group("walk_cycle_512");
    group.throughput(Throughput::Elements(1));
    let mut i = 0;
    group.bench_function("rasterise", |b| {
        b.iter(|| {
            i = (i + 1) % WALK_FRAMES as usize;
            rasterizer
                .render_into(&scenes[i], &mut frame)
                .expect("renders");
            black_box(frame.as_bytes()[0]);
        })
    });
    let mut bytes = Vec::with_capacity(1 << 20);
    group.bench_function("rasterise_and_encode_png", |b| {
        b.iter(|| {
            i = (i + 1) % WALK_FRAMES as usize;
            rasterizer
                .render_into(&scenes[i], &mut frame)
                .expect("renders");
            bytes.clear();
            encode_png(&frame, &mut bytes).expect("encodes");
            black_box(bytes.len());
        })
    });
    let dir = tempfile::tempdir().expect("temp dir");
    let cancel = AtomicBool::new(false);
    group.throughput(Throughput::Elements(WALK_FRAMES as u64));
    group.sample_size(10);
    group.bench_function("png_sequence_to_disk", |b| {
        b.iter(|| {
            let sink = PngSequenceSink::new(dir.path().join("seq"), "walk");
            export(&options, 24, WALK_FRAMES, walk_cycle, sink, &cancel, |_| {}).expect("exports");
        })
    });
    for quantizer in [GifQuantizer::Oklab, GifQuantizer::NeuQuant] {
        group.bench_function(format!("gif_to_disk_{quantizer:?}"), |b| {
            b.iter(|| {
                let sink = GifSink::new(
                    dir.path().join("walk.gif"),
                    GifOptions {
                        quantizer,
                        ..GifOptions::default()
                    },
                );
                export(&options, 24, WALK_FRAMES, walk_cycle, sink, &cancel, |_| {})
                    .expect("exports");
            })
        });
    }
    group.bench_function("apng_to_disk", |b| {
        b.iter(|| {
            let sink = ApngSink::new(dir.path().join("walk.apng"), Looping::Forever);
            export(&options, 24, WALK_FRAMES, walk_cycle, sink, &cancel, |_| {}).expect("exports");
        })
    });
    group.finish();

    let big = RenderOptions::new(1920, 1080);
    let mut rasterizer = Rasterizer::new(big).expect("valid size");
    let mut frame = RgbaFrame::new(1920, 1080);
    let scenes: Vec<FrameScene> = (0..4).map(many_shapes).collect();
    let mut group = c.benchmark_group("shapes_1000_1080p");
    group.throughput(Throughput::Elements(1));
    group.sample_size(20);
    let mut i = 0;
    group.bench_function("rasterise", |b| {
        b.iter(|| {
            i = (i + 1) % scenes.len();
            rasterizer
                .render_into(&scenes[i], &mut frame)
                .expect("renders");
            black_box(frame.as_bytes()[0]);
        })
    });
    group.bench_function("rasterise_and_encode_png", |b| {
        b.iter(|| {
            i = (i + 1) % scenes.len();
            rasterizer
                .render_into(&scenes[i], &mut frame)
                .expect("renders");
            bytes.clear();
            encode_png(&frame, &mut bytes).expect("encodes");
            black_box(bytes.len());
        })
    });
    group.finish();
}

/// Prints each quantiser's error on the walk cycle: the GIF decoded back against the rendered
/// frames, per channel in sRGB8.
fn report_quantizer_error() {
    let options = RenderOptions::new(512, 512);
    let rendered: Vec<RgbaFrame> = (0..WALK_FRAMES)
        .map(|i| render_frame(&walk_cycle(i), &options).expect("renders"))
        .collect();
    let dir = tempfile::tempdir().expect("temp dir");
    for quantizer in [GifQuantizer::Oklab, GifQuantizer::NeuQuant] {
        let path = dir.path().join("q.gif");
        let start = Instant::now();
        let sink = GifSink::new(
            &path,
            GifOptions {
                quantizer,
                ..GifOptions::default()
            },
        );
        export(
            &options,
            24,
            WALK_FRAMES,
            walk_cycle,
            sink,
            &AtomicBool::new(false),
            |_| {},
        )
        .expect("exports");
        let elapsed = start.elapsed();
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::RGBA);
        let bytes = std::fs::read(&path).expect("readable");
        let mut decoder = opts.read_info(Cursor::new(&bytes)).expect("a GIF");
        let (mut sum_sq, mut max, mut n, mut wrong) = (0.0f64, 0u8, 0u64, 0u64);
        let mut k = 0;
        while let Some(f) = decoder.read_next_frame().expect("decodes") {
            for (got, want) in f
                .buffer
                .chunks_exact(4)
                .zip(rendered[k].as_bytes().chunks_exact(4))
            {
                let mut off = false;
                for (g, w) in got.iter().zip(want).take(3) {
                    let d = g.abs_diff(*w);
                    sum_sq += (d as f64).powi(2);
                    max = max.max(d);
                    off |= d > 2;
                }
                wrong += off as u64;
                n += 3;
            }
            k += 1;
        }
        eprintln!(
            "gif quantizer {quantizer:?}: RMSE {:.2}/255 per channel, max {max}, {:.2}% of pixels off by more than 2, {} bytes, {:.0} ms for {WALK_FRAMES} frames",
            (sum_sq / n as f64).sqrt(),
            100.0 * wrong as f64 / (n / 3) as f64,
            bytes.len(),
            elapsed.as_secs_f64() * 1000.0,
        );
    }
}

fn benches(c: &mut Criterion) {
    report_quantizer_error();
    bench_raster(c);
}

criterion_group!(raster, benches);
criterion_main!(raster);
