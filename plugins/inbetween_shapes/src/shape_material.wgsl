// A shape's fill, or an image part's texture tinted by its fill: ColorMaterial's colour handling,
// with the texture filtered by hand so that its edges show no fringe (`filter.wgsl`). A flat
// shape has no texture and gets Bevy's 1x1 white fallback, so the texel is (1, 1, 1, 1) and the
// output is the fill.
#import bevy_sprite::{
    mesh2d_vertex_output::VertexOutput,
    mesh2d_view_bindings::view,
}
#import inbetween_shapes::filter::{filtered, tinted}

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
// The image's texels in the texture, (x, y, width, height); width 0: the whole texture.
@group(#{MATERIAL_BIND_GROUP}) @binding(2) var<uniform> region: vec4<f32>;

@fragment
fn fragment(mesh: VertexOutput) -> @location(0) vec4<f32> {
    var output_color = tinted(filtered(image, mesh.uv, region), color);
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
