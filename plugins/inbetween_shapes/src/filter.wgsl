// An image's texel at a point, filtered so that its edges show no fringe: shared by a shape's
// material and a batch's.
//
// Bilinear filtering of a straight-alpha image blends the colour of transparent texels (often
// black) into the edge. So the four texels around the sample point are read unfiltered
// (`textureLoad` of an sRGB texture gives linear light), premultiplied, and blended with the
// bilinear weights (OpenGL 4.6 core spec, section 8.14.2, LINEAR with CLAMP_TO_EDGE: texel
// centres at (i + 0.5) / size):
//
//   p = uv * size - 0.5,  i = floor(p),  f = p - i
//   t = lerp(lerp(P(i), P(i + (1, 0)), f.x), lerp(P(i + (0, 1)), P(i + (1, 1)), f.x), f.y)
//   P(x, y) = (rgb * a, a) of the texel at (x, y), clamped to the image
//
// The export's CPU sampler (inbetween_export::texture) is the same formula.
#define_import_path inbetween_shapes::filter

fn premultiplied(image: texture_2d<f32>, at: vec2<i32>, lo: vec2<i32>, hi: vec2<i32>) -> vec4<f32> {
    let c = textureLoad(image, clamp(at, lo, hi), 0);
    return vec4(c.rgb * c.a, c.a);
}

// The premultiplied texel of `image` at `uv` (0..1 over the image), the image being `region`
// of the texture, (x, y, width, height) in texels (width 0: the whole texture). An image packed
// into an atlas is filtered as if it were alone: clamped to its own edge.
fn filtered(image: texture_2d<f32>, uv: vec2<f32>, region: vec4<f32>) -> vec4<f32> {
    var origin = vec2<i32>(0);
    var size = vec2<i32>(textureDimensions(image));
    if region.z > 0.0 {
        origin = vec2<i32>(region.xy);
        size = vec2<i32>(region.zw);
    }
    let lo = origin;
    let hi = origin + size - vec2<i32>(1);
    let p = uv * vec2<f32>(size) - 0.5;
    let i = vec2<i32>(floor(p)) + origin;
    let f = p - floor(p);
    let bottom = mix(premultiplied(image, i, lo, hi), premultiplied(image, i + vec2(1, 0), lo, hi), f.x);
    let top = mix(premultiplied(image, i + vec2(0, 1), lo, hi), premultiplied(image, i + vec2(1, 1), lo, hi), f.x);
    return mix(bottom, top, f.y);
}

// Straight alpha for Bevy's blend: the premultiplied texel `t` un-premultiplied, times `tint`.
fn tinted(t: vec4<f32>, tint: vec4<f32>) -> vec4<f32> {
    if t.a > 0.0 {
        return vec4(t.rgb / t.a * tint.rgb, t.a * tint.a);
    }
    return vec4(0.0);
}
