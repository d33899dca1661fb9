// A shape's fill, or an image part's texture tinted by its fill: ColorMaterial's colour handling,
// with the texture filtered by hand so that its edges show no fringe.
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
// The export's CPU sampler (inbetween_export::texture) is the same formula. A flat shape has no
// texture and gets Bevy's 1x1 white fallback, so t = (1, 1, 1, 1) and the output is the fill.
#import bevy_sprite::{
    mesh2d_vertex_output::VertexOutput,
    mesh2d_view_bindings::view,
}

#ifdef TONEMAP_IN_SHADER
#import bevy_core_pipeline::tonemapping
#endif
#ifdef SRGB_OUTPUT
#import bevy_render::color_operations::linear_to_srgb
#endif
#ifdef OKLAB_OUTPUT
#import bevy_render::color_operations::linear_rgb_to_oklab
#endif

@group(#{MATERIAL_BIND_GROUP}) @binding(0) var<uniform> color: vec4<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(1) var image: texture_2d<f32>;
// The image's texels in the texture, (x, y, width, height); width 0: the whole texture. An
// image packed into an atlas is filtered as if it were alone: clamped to its own edge.
@group(#{MATERIAL_BIND_GROUP}) @binding(2) var<uniform> region: vec4<f32>;

fn premultiplied(at: vec2<i32>, lo: vec2<i32>, hi: vec2<i32>) -> vec4<f32> {
    let c = textureLoad(image, clamp(at, lo, hi), 0);
    return vec4(c.rgb * c.a, c.a);
}

fn filtered(uv: vec2<f32>) -> vec4<f32> {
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
    let bottom = mix(premultiplied(i, lo, hi), premultiplied(i + vec2(1, 0), lo, hi), f.x);
    let top = mix(premultiplied(i + vec2(0, 1), lo, hi), premultiplied(i + vec2(1, 1), lo, hi), f.x);
    return mix(bottom, top, f.y);
}

@fragment
fn fragment(mesh: VertexOutput) -> @location(0) vec4<f32> {
    let t = filtered(mesh.uv);
    // Straight alpha for Bevy's blend: the texel's colour times the tint, its alpha times the
    // tint's.
    var output_color: vec4<f32> = vec4(0.0);
    if t.a > 0.0 {
        output_color = vec4(t.rgb / t.a * color.rgb, t.a * color.a);
    }
#ifdef TONEMAP_IN_SHADER
    output_color = tonemapping::tone_mapping(output_color, view.color_grading);
#endif
#ifdef SRGB_OUTPUT
    output_color = vec4(linear_to_srgb(output_color.rgb), output_color.a);
#endif
#ifdef OKLAB_OUTPUT
    output_color = vec4(linear_rgb_to_oklab(output_color.rgb), output_color.a);
#endif
    return output_color;
}
