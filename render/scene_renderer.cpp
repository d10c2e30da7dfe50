// The scene renderer (see scene_renderer.h).

#include "render/scene_renderer.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/antialiasing.h"
#include "render/gl_api.h"

namespace nsr::render {
namespace {

// ---------------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------------

// Texels per side of the shadow map for a width x height image: the power of two at or above
// 0.8 x the larger side, within [128, 1024] (512 at 640x480, 128 at 84x84). The light's frustum
// is fitted to the shadow casters' bounds in light space (the robot, table and object, not the
// floor), so 512 texels give about the density 1024 gave over the whole scene. The map's clear
// and fill are the largest fixed cost of a small frame on llvmpipe.
int shadow_map_size(int width, int height) {
  const int wanted = static_cast<int>(0.8 * std::max(width, height));
  int size = 128;
  while (size < wanted && size < 1024) size *= 2;
  return size;
}
// Tessellation of the primitives. The sphere is the goal marker, a few pixels to a few dozen
// across: 400 triangles keep it round (each triangle costs llvmpipe set-up time in both passes).
constexpr int kSphereSlices = 20;                        // around z
constexpr int kSphereStacks = 10;                        // pole to pole
constexpr int kCylinderSlices = 32;                      // around z
constexpr float kBackground[3] = {0.62f, 0.66f, 0.72f};  // sRGB clear colour

// ---------------------------------------------------------------------------------------------
// Shaders
// ---------------------------------------------------------------------------------------------

// Depth-only pass from the light (world-space vertices).
constexpr const char* kShadowVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 light_view_projection;
void main() { gl_Position = light_view_projection * vec4(position, 1.0); }
)";
constexpr const char* kShadowFragment = R"(#version 330 core
void main() {}
)";

// The lit pass: vertices arrive in world coordinates with their visual's linear colour (the
// whole frame is one draw); lighting is linear and the sRGB framebuffer encodes the result.
constexpr const char* kLitVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 colour;
uniform mat4 view_projection;
uniform mat4 light_view_projection;
out vec3 world_position;
out vec3 world_normal;
out vec4 light_position;
flat out vec3 linear_colour;
void main() {
  world_position = position;
  world_normal = normal;
  linear_colour = colour;
  light_position = light_view_projection * vec4(position, 1.0);
  gl_Position = view_projection * vec4(position, 1.0);
}
)";
// Per-fragment work dominates the frame on llvmpipe, so the shader is kept lean: the base colour
// arrives already linear (converted once per visual on the CPU), and the PCF is four bilinear
// comparison taps on a 2x2 grid one texel apart (each tap blends 2x2 texels, so the kernel still
// spans the 3x3 texels of the former nine taps, with smoother weights).
constexpr const char* kLitFragment = R"(
in vec3 world_position;
in vec3 world_normal;
in vec4 light_position;
flat in vec3 linear_colour;
uniform vec3 light_direction;
uniform vec3 eye;
uniform sampler2DShadow shadow_map;
uniform vec2 shadow_half_texel;  // half a shadow-map texel in texture coordinates
out vec4 fragment;
float lit_fraction(float n_dot_l) {
  vec3 p = light_position.xyz / light_position.w * 0.5 + 0.5;
  if (p.x < 0.0 || p.x > 1.0 || p.y < 0.0 || p.y > 1.0 || p.z > 1.0) return 1.0;
  float z = p.z - mix(0.0015, 0.0004, n_dot_l);
  vec2 d = shadow_half_texel;
  return 0.25 * (texture(shadow_map, vec3(p.x - d.x, p.y - d.y, z)) +
                 texture(shadow_map, vec3(p.x + d.x, p.y - d.y, z)) +
                 texture(shadow_map, vec3(p.x - d.x, p.y + d.y, z)) +
                 texture(shadow_map, vec3(p.x + d.x, p.y + d.y, z)));
}
void main() {
  vec3 n = normalize(world_normal);
  vec3 v = normalize(eye - world_position);
  if (dot(n, v) < 0.0) n = -n;  // two-sided: meshes of any winding
  float n_dot_l = max(dot(n, light_direction), 0.0);
  float lit = n_dot_l > 0.0 ? lit_fraction(n_dot_l) : 0.0;
  vec3 h = normalize(light_direction + v);
  float s1 = max(dot(n, h), 0.0), s2 = s1 * s1, s4 = s2 * s2, s8 = s4 * s4, s16 = s8 * s8;
  float s32 = s16 * s16;
  float specular = n_dot_l > 0.0 ? s32 * s32 : 0.0;  // (n . h)^64 by squaring
  vec3 c = linear_colour * (0.25 + 0.85 * n_dot_l * lit) + vec3(0.15 * specular * lit);
  fragment = vec4(c, 1.0);  // linear: the sRGB framebuffer encodes it
}
)";

// The lit fragment shader's full source.
std::string lit_fragment_source() { return std::string("#version 330 core\n") + kLitFragment; }

// ---------------------------------------------------------------------------------------------
// Geometry
// ---------------------------------------------------------------------------------------------

// Triangles on the CPU: interleaved position and normal, 6 floats a vertex.
struct MeshData {
  std::vector<float> vertices;
  std::vector<unsigned> indices;

  // Appends a vertex; returns its index.
  unsigned add(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
    vertices.insert(vertices.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()});
    return static_cast<unsigned>(vertices.size() / 6 - 1);
  }
};

// A mesh's triangles with their bounds in its own frame. Meshes stay on the CPU: each frame
// gathers every visual's triangles, in world coordinates, into one vertex buffer drawn with one
// call per pass (llvmpipe spends ~70 us on each draw call, more than on the triangles).
struct Mesh {
  MeshData data;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

// The box [-1, 1]^3 with flat faces.
MeshData unit_box() {
  MeshData data;
  for (int axis = 0; axis < 3; ++axis) {
    for (const float sign : {-1.0f, 1.0f}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = sign;
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      unsigned corner[4];
      const float us[4] = {-1, 1, 1, -1}, ws[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3f p = n;
        p[u] = us[k];
        p[w] = ws[k];
        corner[k] = data.add(p, n);
      }
      data.indices.insert(data.indices.end(),
                          {corner[0], corner[1], corner[2], corner[0], corner[2], corner[3]});
    }
  }
  return data;
}

// The cylinder of radius 1 along z in [-1, 1], with caps.
MeshData unit_cylinder() {
  MeshData data;
  const float step = 2.0f * std::numbers::pi_v<float> / kCylinderSlices;
  for (int i = 0; i < kCylinderSlices; ++i) {
    const float a0 = i * step, a1 = (i + 1) * step;
    const Eigen::Vector3f r0(std::cos(a0), std::sin(a0), 0), r1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3f z = Eigen::Vector3f::UnitZ();
    const unsigned b0 = data.add(r0 - z, r0), b1 = data.add(r1 - z, r1);
    const unsigned t0 = data.add(r0 + z, r0), t1 = data.add(r1 + z, r1);
    data.indices.insert(data.indices.end(), {b0, b1, t1, b0, t1, t0});
    for (const float sign : {-1.0f, 1.0f}) {
      const Eigen::Vector3f n = sign * z;
      const unsigned c = data.add(n, n), e0 = data.add(r0 + n, n), e1 = data.add(r1 + n, n);
      data.indices.insert(data.indices.end(), {c, e0, e1});
    }
  }
  return data;
}

// The sphere of radius 1.
MeshData unit_sphere() {
  MeshData data;
  for (int i = 0; i <= kSphereStacks; ++i) {
    const float polar = std::numbers::pi_v<float> * i / kSphereStacks;
    for (int j = 0; j <= kSphereSlices; ++j) {
      const float a = 2.0f * std::numbers::pi_v<float> * j / kSphereSlices;
      const Eigen::Vector3f p(std::sin(polar) * std::cos(a), std::sin(polar) * std::sin(a),
                              std::cos(polar));
      data.add(p, p);
    }
  }
  const unsigned row = kSphereSlices + 1;
  for (unsigned i = 0; i < static_cast<unsigned>(kSphereStacks); ++i) {
    for (unsigned j = 0; j < static_cast<unsigned>(kSphereSlices); ++j) {
      const unsigned a = i * row + j, b = a + row;
      data.indices.insert(data.indices.end(), {a, b, b + 1, a, b + 1, a + 1});
    }
  }
  return data;
}

// The triangles of the mesh file `path` (every mesh of the file, in the file's own frame as
// sim/mesh_library reads them); throws std::runtime_error naming the file.
MeshData load_mesh_file(const std::string& path) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals);
  if (scene == nullptr)
    throw std::runtime_error("render: cannot load mesh '" + path +
                             "': " + importer.GetErrorString());
  MeshData data;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const unsigned first = static_cast<unsigned>(data.vertices.size() / 6);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const aiVector3D n = mesh->HasNormals() ? mesh->mNormals[v] : aiVector3D(0, 0, 1);
      data.add(Eigen::Vector3f(p.x, p.y, p.z), Eigen::Vector3f(n.x, n.y, n.z));
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      for (unsigned k = 0; k < 3; ++k) data.indices.push_back(first + face.mIndices[k]);
    }
  }
  if (data.indices.empty())
    throw std::runtime_error("render: mesh '" + path + "' has no triangles");
  return data;
}

// The mesh of `data`, with its bounds.
Mesh make_mesh(MeshData data) {
  Mesh mesh;
  mesh.min = Eigen::Vector3d::Constant(INFINITY);
  mesh.max = Eigen::Vector3d::Constant(-INFINITY);
  for (std::size_t i = 0; i < data.vertices.size(); i += 6) {
    const Eigen::Vector3d p(data.vertices[i], data.vertices[i + 1], data.vertices[i + 2]);
    mesh.min = mesh.min.cwiseMin(p);
    mesh.max = mesh.max.cwiseMax(p);
  }
  mesh.data = std::move(data);
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// GL helpers
// ---------------------------------------------------------------------------------------------

// Compiles one shader; throws std::runtime_error with the compiler's log.
GLuint compile(const GlApi& gl, GLenum type, const char* source) {
  const GLuint shader = gl.CreateShader(type);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    gl.GetShaderInfoLog(shader, sizeof(log), nullptr, log);
    throw std::runtime_error(std::string("render: shader does not compile: ") + log);
  }
  return shader;
}

// Links a program of the two shader sources; throws std::runtime_error with the log.
GLuint link(const GlApi& gl, const char* vertex, const char* fragment) {
  const GLuint program = gl.CreateProgram();
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, vertex);
  const GLuint fs = compile(gl, GL_FRAGMENT_SHADER, fragment);
  gl.AttachShader(program, vs);
  gl.AttachShader(program, fs);
  gl.LinkProgram(program);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    gl.GetProgramInfoLog(program, sizeof(log), nullptr, log);
    throw std::runtime_error(std::string("render: shaders do not link: ") + log);
  }
  return program;
}

// Throws std::runtime_error naming `what` when the bound draw framebuffer is incomplete.
void check_framebuffer(const GlApi& gl, GLenum target, const char* what) {
  const GLenum status = gl.CheckFramebufferStatus(target);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error(std::string("render: incomplete framebuffer (") + what + "), status " +
                             std::to_string(status));
}

// The sRGB colour `c` in linear light (the standard sRGB transfer function, per channel).
Eigen::Vector3f to_linear(const Eigen::Vector4d& c) {
  Eigen::Vector3f out;
  for (int i = 0; i < 3; ++i) {
    const double x = c[i];
    out[i] = static_cast<float>(x < 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
  }
  return out;
}

// Column-major floats of `m` for glUniformMatrix*.
Eigen::Matrix4f to_float(const Eigen::Matrix4d& m) { return m.cast<float>(); }

// Orthographic projection of the box [l, r] x [b, t] x [-n, -f] (OpenGL).
Eigen::Matrix4d orthographic(double l, double r, double b, double t, double n, double f) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  P(0, 0) = 2.0 / (r - l);
  P(1, 1) = 2.0 / (t - b);
  P(2, 2) = -2.0 / (f - n);
  P(0, 3) = -(r + l) / (r - l);
  P(1, 3) = -(t + b) / (t - b);
  P(2, 3) = -(f + n) / (f - n);
  return P;
}

// World-to-camera matrix of an eye at `eye` looking at `target` (OpenGL convention).
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(f.dot(up)) > 0.9999) up = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.block<1, 3>(0, 0) = s.transpose();
  V.block<1, 3>(1, 0) = u.transpose();
  V.block<1, 3>(2, 0) = -f.transpose();
  V(0, 3) = -s.dot(eye);
  V(1, 3) = -u.dot(eye);
  V(2, 3) = f.dot(eye);
  return V;
}

}  // namespace

// One visual of a frame: its mesh, pose and colour, where it is, and where its vertices go in
// the frame's vertex buffer.
struct Draw {
  const Mesh* mesh = nullptr;
  Eigen::Matrix4d model;          // mesh frame to world, with the visual's scale
  Eigen::Matrix3f normal_matrix;  // its inverse transpose, for normals
  Eigen::Vector3f linear_colour;  // the visual's sRGB colour in linear light
  Eigen::Vector3d min_W, max_W;   // its world bounding box
  bool casts_shadow = true;       // whether the shadow pass draws it
  unsigned first_vertex = 0;      // index of its first vertex in the frame's buffer
};

// ---------------------------------------------------------------------------------------------
// Resources
// ---------------------------------------------------------------------------------------------

struct SceneRenderer::Resources {
  GLuint shadow_program = 0, lit_program = 0;
  GLint shadow_light_view_projection = -1;
  GLint view_projection = -1, light_view_projection = -1;
  GLint light_direction = -1, eye = -1, shadow_map = -1;
  Mesh box, cylinder, sphere;
  std::unordered_map<std::string, Mesh> meshes;  // by path
  // The frame's triangles: every visual's vertices in world (position, normal, linear colour: 9
  // floats each), and their indices, the lit pass's (all, front to back) then the shadow pass's.
  GLuint frame_vao = 0, frame_vbo = 0, frame_ebo = 0;
  std::vector<float> frame_vertices;
  std::vector<unsigned> frame_indices;
  std::vector<Draw> draws;                   // the frame's visuals (reused between frames)
  std::vector<Draw*> lit_order;              // the same, front to back, the floor last
  Eigen::Vector3d scene_min, scene_max;      // the frame's world bounds of every visual
  Eigen::Vector3d casters_min, casters_max;  // ... and of those that cast shadows
  std::size_t lit_index_count = 0;           // the lit pass's indices (first in frame_indices)
  std::size_t shadow_index_count = 0;        // the shadow pass's (after them)
  GLint shadow_half_texel = -1;
  GLuint shadow_fbo = 0, shadow_texture = 0;
  int shadow_size = 0;  // texels per side of the current shadow map
  GLuint frame_fbo = 0, frame_colour = 0, frame_depth = 0;  // the lit frame
  int width = 0, height = 0;                                // of the current frame framebuffer
  std::vector<std::uint8_t> readback;                       // its RGBA rows, bottom row first
  Antialiasing antialiasing;                                // and its post-process
};

SceneRenderer::SceneRenderer()
    : context_(std::make_unique<OsmesaContext>(16, 16)), resources_(std::make_unique<Resources>()) {
  const GlApi& gl = context_->gl();
  Resources& r = *resources_;
  r.shadow_program = link(gl, kShadowVertex, kShadowFragment);
  r.shadow_light_view_projection = gl.GetUniformLocation(r.shadow_program, "light_view_projection");
  r.lit_program = link(gl, kLitVertex, lit_fragment_source().c_str());
  r.view_projection = gl.GetUniformLocation(r.lit_program, "view_projection");
  r.light_view_projection = gl.GetUniformLocation(r.lit_program, "light_view_projection");
  r.light_direction = gl.GetUniformLocation(r.lit_program, "light_direction");
  r.eye = gl.GetUniformLocation(r.lit_program, "eye");
  r.shadow_map = gl.GetUniformLocation(r.lit_program, "shadow_map");
  r.shadow_half_texel = gl.GetUniformLocation(r.lit_program, "shadow_half_texel");
  r.box = make_mesh(unit_box());
  r.cylinder = make_mesh(unit_cylinder());
  r.sphere = make_mesh(unit_sphere());
  gl.GenVertexArrays(1, &r.frame_vao);
  gl.BindVertexArray(r.frame_vao);
  gl.GenBuffers(1, &r.frame_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, r.frame_vbo);
  gl.GenBuffers(1, &r.frame_ebo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r.frame_ebo);
  constexpr GLsizei kStride = 9 * sizeof(float);
  for (GLuint attribute = 0; attribute < 3; ++attribute) {
    gl.EnableVertexAttribArray(attribute);
    gl.VertexAttribPointer(attribute, 3, GL_FLOAT, GL_FALSE, kStride,
                           reinterpret_cast<void*>(attribute * 3 * sizeof(float)));
  }
  gl.BindVertexArray(0);

  GLint max_renderbuffer = 0;
  gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_renderbuffer);
  max_size_ = std::min(16384, static_cast<int>(max_renderbuffer));
}

SceneRenderer::~SceneRenderer() = default;  // destroying the context frees its GL objects

Image SceneRenderer::render(const sim::SceneSnapshot& snapshot, const Camera& camera, int width,
                            int height) {
  Image image;
  render(snapshot, camera, width, height, image);
  return image;
}

void SceneRenderer::render(const sim::SceneSnapshot& snapshot, const Camera& camera, int width,
                           int height, Image& image) {
  if (width < 1 || height < 1 || width > max_size_ || height > max_size_)
    throw std::invalid_argument("render: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " outside 1x1 to " +
                                std::to_string(max_size_) + "x" + std::to_string(max_size_));
  context_->make_current();

  prepare_framebuffers(width, height);
  collect_visuals(snapshot);
  const Eigen::Matrix4d light_matrix = light_view_projection();
  upload_triangles(camera);
  draw_passes(camera, width, height, light_matrix, image);
}

// The light comes from above, slightly from the robot's front left.
const Eigen::Vector3d kTowardsLight = Eigen::Vector3d(0.35, 0.25, 1.0).normalized();

void SceneRenderer::prepare_framebuffers(int width, int height) {
  const GlApi& gl = context_->gl();
  Resources& r = *resources_;
  // The shadow map for this size: a depth texture compared in the shader (hardware PCF).
  const int shadow_size = shadow_map_size(width, height);
  if (shadow_size != r.shadow_size) {
    if (r.shadow_fbo) {
      gl.DeleteFramebuffers(1, &r.shadow_fbo);
      gl.DeleteTextures(1, &r.shadow_texture);
    }
    gl.GenTextures(1, &r.shadow_texture);
    gl.BindTexture(GL_TEXTURE_2D, r.shadow_texture);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, shadow_size, shadow_size, 0,
                  GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    gl.GenFramebuffers(1, &r.shadow_fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, r.shadow_fbo);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r.shadow_texture,
                            0);
    gl.DrawBuffer(GL_NONE);
    gl.ReadBuffer(GL_NONE);
    check_framebuffer(gl, GL_FRAMEBUFFER, "shadow map");
    r.shadow_size = shadow_size;
  }

  // The frame's framebuffer (colour and depth) at this size.
  if (width != r.width || height != r.height) {
    if (r.frame_fbo) {
      gl.DeleteFramebuffers(1, &r.frame_fbo);
      gl.DeleteRenderbuffers(1, &r.frame_colour);
      gl.DeleteRenderbuffers(1, &r.frame_depth);
    }
    gl.GenRenderbuffers(1, &r.frame_colour);
    gl.BindRenderbuffer(GL_RENDERBUFFER, r.frame_colour);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_SRGB8_ALPHA8, width, height);
    gl.GenRenderbuffers(1, &r.frame_depth);
    gl.BindRenderbuffer(GL_RENDERBUFFER, r.frame_depth);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_DEPTH_COMPONENT24, width, height);
    gl.GenFramebuffers(1, &r.frame_fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, r.frame_fbo);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                               r.frame_colour);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r.frame_depth);
    check_framebuffer(gl, GL_FRAMEBUFFER, "frame");
    r.width = width;
    r.height = height;
    r.readback.resize(static_cast<std::size_t>(width) * height * 4);
  }
}

void SceneRenderer::collect_visuals(const sim::SceneSnapshot& snapshot) {
  Resources& r = *resources_;
  // The mesh and model matrix (mesh frame to world) of every visual; meshes load once.
  std::vector<Draw>& draws = r.draws;
  draws.clear();
  Eigen::Vector3d& scene_min = r.scene_min;
  Eigen::Vector3d& scene_max = r.scene_max;
  scene_min = Eigen::Vector3d::Constant(INFINITY);
  scene_max = Eigen::Vector3d::Constant(-INFINITY);
  for (const sim::SceneVisual& visual : snapshot.visuals) {
    const Mesh* mesh = nullptr;
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();
    switch (visual.kind) {
      case sim::SceneVisual::Kind::kMesh: {
        auto it = r.meshes.find(visual.mesh_path);
        if (it == r.meshes.end())
          it =
              r.meshes.emplace(visual.mesh_path, make_mesh(load_mesh_file(visual.mesh_path))).first;
        mesh = &it->second;
        scale = visual.scale;
        break;
      }
      case sim::SceneVisual::Kind::kBox:
        mesh = &r.box;
        scale = visual.half_extents;
        break;
      case sim::SceneVisual::Kind::kCylinder:
        mesh = &r.cylinder;
        scale = Eigen::Vector3d(visual.radius, visual.radius, visual.half_length);
        break;
      case sim::SceneVisual::Kind::kSphere:
        mesh = &r.sphere;
        scale = Eigen::Vector3d::Constant(visual.radius);
        break;
    }
    if (!(scale.array().abs() > 1e-12).all()) continue;  // nothing to see
    Draw draw;
    draw.mesh = mesh;
    draw.model = visual.X_WV.matrix() *
                 Eigen::Vector4d(scale.x(), scale.y(), scale.z(), 1.0).asDiagonal().toDenseMatrix();
    draw.normal_matrix = draw.model.topLeftCorner<3, 3>().inverse().transpose().cast<float>();
    draw.linear_colour = to_linear(visual.rgba);
    draw.min_W = Eigen::Vector3d::Constant(INFINITY);
    draw.max_W = Eigen::Vector3d::Constant(-INFINITY);
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p_M((corner & 1) ? mesh->max.x() : mesh->min.x(),
                                (corner & 2) ? mesh->max.y() : mesh->min.y(),
                                (corner & 4) ? mesh->max.z() : mesh->min.z());
      const Eigen::Vector3d p_W = (draw.model * p_M.homogeneous()).head<3>();
      draw.min_W = draw.min_W.cwiseMin(p_W);
      draw.max_W = draw.max_W.cwiseMax(p_W);
    }
    scene_min = scene_min.cwiseMin(draw.min_W);
    scene_max = scene_max.cwiseMax(draw.max_W);
    draws.push_back(draw);
  }
  // The light comes from above, so a visual entirely below every other one (the floor) shades
  // nothing: the shadow pass skips it. What casts shadows bounds where shadows can fall.
  Eigen::Vector3d& casters_min = r.casters_min;
  Eigen::Vector3d& casters_max = r.casters_max;
  casters_min = Eigen::Vector3d::Constant(INFINITY);
  casters_max = Eigen::Vector3d::Constant(-INFINITY);
  for (Draw& draw : draws) {
    double lowest_other = INFINITY;
    for (const Draw& other : draws)
      if (&other != &draw) lowest_other = std::min(lowest_other, other.min_W.z());
    draw.casts_shadow = !(draw.max_W.z() <= lowest_other + 1e-6);
    if (!draw.casts_shadow) continue;
    casters_min = casters_min.cwiseMin(draw.min_W);
    casters_max = casters_max.cwiseMax(draw.max_W);
  }
  if (!(casters_min.array() <= casters_max.array()).all()) {  // nothing casts: any small box
    casters_min = scene_min;
    casters_max = scene_max;
  }
}

Eigen::Matrix4d SceneRenderer::light_view_projection() const {
  const Resources& r = *resources_;
  // The light: a directional light from above (kTowardsLight). Its
  // orthographic view spans, across the light, the casters' bounds (a shadow falls within its
  // caster's outline seen from the light) and, along it, the whole scene's (with a small
  // margin): the shadow map's texels go where shadows can be.
  const Eigen::Vector3d& towards_light = kTowardsLight;
  const std::vector<Draw>& draws = r.draws;
  const Eigen::Vector3d& scene_min = r.scene_min;
  const Eigen::Vector3d& scene_max = r.scene_max;
  const Eigen::Vector3d& casters_min = r.casters_min;
  const Eigen::Vector3d& casters_max = r.casters_max;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 1.0;
  if (!draws.empty()) {
    centre = 0.5 * (scene_min + scene_max);
    radius = std::max(0.5 * (scene_max - scene_min).norm(), 1e-3);
  }
  const Eigen::Matrix4d light_view = look_at(centre + 2.0 * radius * towards_light, centre);
  Eigen::Vector3d light_min = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d light_max = Eigen::Vector3d::Constant(-INFINITY);
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p_W((corner & 1) ? scene_max.x() : scene_min.x(),
                              (corner & 2) ? scene_max.y() : scene_min.y(),
                              (corner & 4) ? scene_max.z() : scene_min.z());
    const Eigen::Vector3d p_Wc((corner & 1) ? casters_max.x() : casters_min.x(),
                               (corner & 2) ? casters_max.y() : casters_min.y(),
                               (corner & 4) ? casters_max.z() : casters_min.z());
    const Eigen::Vector3d p_L =
        (light_view * (draws.empty() ? centre : p_W).homogeneous()).head<3>();
    const Eigen::Vector3d p_Lc =
        (light_view * (draws.empty() ? centre : p_Wc).homogeneous()).head<3>();
    light_min = light_min.cwiseMin(Eigen::Vector3d(p_Lc.x(), p_Lc.y(), p_L.z()));
    light_max = light_max.cwiseMax(Eigen::Vector3d(p_Lc.x(), p_Lc.y(), p_L.z()));
  }
  const double margin = 0.01 * radius;
  light_min.array() -= margin;
  light_max.array() += margin;
  return orthographic(light_min.x(), light_max.x(), light_min.y(), light_max.y(), -light_max.z(),
                      -light_min.z()) *
         light_view;
}

void SceneRenderer::upload_triangles(const Camera& camera) {
  const GlApi& gl = context_->gl();
  Resources& r = *resources_;
  std::vector<Draw>& draws = r.draws;
  // The frame's triangles in world coordinates: the lit pass's indices front to back with the
  // floor last (llvmpipe tests depth before shading, so fragments hidden behind what is already
  // drawn cost little), then the shadow pass's (the casters only).
  std::vector<Draw*>& lit_order = r.lit_order;
  lit_order.clear();
  for (Draw& draw : draws) lit_order.push_back(&draw);
  const Eigen::Vector3d p_WEye = camera.eye();
  auto eye_distance = [&](const Draw* draw) {
    return (0.5 * (draw->min_W + draw->max_W) - p_WEye).norm();
  };
  std::stable_sort(lit_order.begin(), lit_order.end(), [&](const Draw* a, const Draw* b) {
    if (a->casts_shadow != b->casts_shadow) return a->casts_shadow;
    return eye_distance(a) < eye_distance(b);
  });
  r.frame_vertices.clear();
  r.frame_indices.clear();
  for (Draw* draw_pointer : lit_order) {
    Draw& draw = *draw_pointer;
    const MeshData& mesh = draw.mesh->data;
    draw.first_vertex = static_cast<unsigned>(r.frame_vertices.size() / 9);
    const Eigen::Matrix4f model = to_float(draw.model);
    for (std::size_t i = 0; i < mesh.vertices.size(); i += 6) {
      const Eigen::Vector3f p_M(mesh.vertices[i], mesh.vertices[i + 1], mesh.vertices[i + 2]);
      const Eigen::Vector3f n_M(mesh.vertices[i + 3], mesh.vertices[i + 4], mesh.vertices[i + 5]);
      const Eigen::Vector3f p_W = model.topLeftCorner<3, 3>() * p_M + model.topRightCorner<3, 1>();
      const Eigen::Vector3f n_W = draw.normal_matrix * n_M;
      r.frame_vertices.insert(
          r.frame_vertices.end(),
          {p_W.x(), p_W.y(), p_W.z(), n_W.x(), n_W.y(), n_W.z(), draw.linear_colour.x(),
           draw.linear_colour.y(), draw.linear_colour.z()});
    }
    for (const unsigned index : mesh.indices) r.frame_indices.push_back(draw.first_vertex + index);
  }
  r.lit_index_count = r.frame_indices.size();
  for (const Draw* draw : lit_order) {
    if (!draw->casts_shadow) continue;
    for (const unsigned index : draw->mesh->data.indices)
      r.frame_indices.push_back(draw->first_vertex + index);
  }
  r.shadow_index_count = r.frame_indices.size() - r.lit_index_count;
  gl.BindVertexArray(r.frame_vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, r.frame_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(r.frame_vertices.size() * sizeof(float)),
                r.frame_vertices.data(), GL_STREAM_DRAW);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                static_cast<GLsizeiptr>(r.frame_indices.size() * sizeof(unsigned)),
                r.frame_indices.data(), GL_STREAM_DRAW);
}

void SceneRenderer::draw_passes(const Camera& camera, int width, int height,
                                const Eigen::Matrix4d& light_view_projection, Image& image) {
  const GlApi& gl = context_->gl();
  Resources& r = *resources_;
  gl.Enable(GL_DEPTH_TEST);
  gl.Disable(GL_CULL_FACE);
  gl.Enable(GL_FRAMEBUFFER_SRGB);  // the lit pass writes linear colour, stored sRGB-encoded
  const Eigen::Matrix4f light_matrix = to_float(light_view_projection);
  const int shadow_size = r.shadow_size;
  const std::size_t lit_index_count = r.lit_index_count;
  const std::size_t shadow_index_count = r.shadow_index_count;

  // Pass 1: depth from the light.
  gl.BindFramebuffer(GL_FRAMEBUFFER, r.shadow_fbo);
  gl.Viewport(0, 0, shadow_size, shadow_size);
  gl.Clear(GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(1.5f, 2.0f);
  gl.UseProgram(r.shadow_program);
  gl.UniformMatrix4fv(r.shadow_light_view_projection, 1, GL_FALSE, light_matrix.data());
  if (shadow_index_count > 0)
    gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(shadow_index_count), GL_UNSIGNED_INT,
                    reinterpret_cast<void*>(lit_index_count * sizeof(unsigned)));
  gl.Disable(GL_POLYGON_OFFSET_FILL);

  // Pass 2: lit.
  gl.BindFramebuffer(GL_FRAMEBUFFER, r.frame_fbo);
  gl.Viewport(0, 0, width, height);
  const Eigen::Vector3f background =
      to_linear(Eigen::Vector4d(kBackground[0], kBackground[1], kBackground[2], 1.0));
  gl.ClearColor(background.x(), background.y(), background.z(), 1.0f);  // encoded on write
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.UseProgram(r.lit_program);
  const Eigen::Matrix4f view_projection = to_float(
      camera.projection_matrix(static_cast<double>(width) / height) * camera.view_matrix());
  const Eigen::Vector3f light_direction = kTowardsLight.cast<float>();
  const Eigen::Vector3f eye = camera.eye().cast<float>();
  gl.UniformMatrix4fv(r.view_projection, 1, GL_FALSE, view_projection.data());
  gl.UniformMatrix4fv(r.light_view_projection, 1, GL_FALSE, light_matrix.data());
  gl.Uniform3fv(r.light_direction, 1, light_direction.data());
  gl.Uniform3fv(r.eye, 1, eye.data());
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, r.shadow_texture);
  gl.Uniform1i(r.shadow_map, 0);
  const float half_texel = 0.5f / static_cast<float>(shadow_size);
  const float shadow_half_texel[2] = {half_texel, half_texel};
  gl.Uniform2fv(r.shadow_half_texel, 1, shadow_half_texel);
  if (lit_index_count > 0)
    gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(lit_index_count), GL_UNSIGNED_INT, nullptr);
  gl.BindVertexArray(0);

  // Read back, then anti-alias on the CPU while converting to the Image (render/antialiasing).
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, r.readback.data());
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  const GLenum error = gl.GetError();
  if (error != GL_NO_ERROR)
    throw std::runtime_error("render: OpenGL error " + std::to_string(error));

  r.antialiasing.apply(r.readback.data(), width, height, image);
}

Image render_snapshot(const sim::SceneSnapshot& snapshot, const Camera& camera, int width,
                      int height) {
  SceneRenderer renderer;
  return renderer.render(snapshot, camera, width, height);
}

}  // namespace nsr::render
