// A batch of parts (`batch.rs`): one triangle list whose vertices carry each part's tint and the
// region of the texture that is its image; a flat part's region has x < 0 and draws its tint.
// The same texel and tint as a part's own material (`shape_material.wgsl`, `filter.wgsl`).
#import bevy_sprite::{
    mesh2d_functions as mesh_functions,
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

@group(#{MATERIAL_BIND_GROUP}) @binding(0) var image: texture_2d<f32>;

struct Vertex {
    @builtin(instance_index) instance_index: u32,
    @location(0) position: vec3<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) color: vec4<f32>,
    @location(3) region: vec4<f32>,
};

struct Varyings {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
    // A part's vertices share one region: not interpolated, so its texel numbers stay whole.
    @location(2) @interpolate(flat) region: vec4<f32>,
};

@vertex
fn vertex(v: Vertex) -> Varyings {
    var out: Varyings;
    let world_from_local = mesh_functions::get_world_from_local(v.instance_index);
    let world = mesh_functions::mesh2d_position_local_to_world(world_from_local, vec4(v.position, 1.0));
    out.position = mesh_functions::mesh2d_position_world_to_clip(world);
    out.uv = v.uv;
    out.color = v.color;
    out.region = v.region;
    return out;
}

@fragment
fn fragment(in: Varyings) -> @location(0) vec4<f32> {
    var output_color = in.color;
    if in.region.x >= 0.0 {
        output_color = tinted(filtered(image, in.uv, in.region), in.color);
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
