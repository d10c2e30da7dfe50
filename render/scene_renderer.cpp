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

#include "render/gl_api.h"

namespace nsr::render {
namespace {

// ---------------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------------

constexpr int kSamples = 4;                              // MSAA samples (fewer if GL allows fewer)
// Texels per side of the shadow map. The light's frustum is fitted to the scene's bounds in
// light space (not a bounding sphere), so 1024 texels give about the texel density 2048 gave
// over the sphere, at a quarter of the fill and clear cost (the largest fixed cost per frame).
constexpr int kShadowMapSize = 1024;
constexpr int kSphereSlices = 32;                        // around z
constexpr int kSphereStacks = 16;                        // pole to pole
constexpr int kCylinderSlices = 32;                      // around z
constexpr float kBackground[3] = {0.62f, 0.66f, 0.72f};  // sRGB clear colour

// ---------------------------------------------------------------------------------------------
// Shaders
// ---------------------------------------------------------------------------------------------

// Depth-only pass from the light.
constexpr const char* kShadowVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 light_mvp;
void main() { gl_Position = light_mvp * vec4(position, 1.0); }
)";
constexpr const char* kShadowFragment = R"(#version 330 core
void main() {}
)";

// The lit pass: colours are sRGB, lighting is linear, output is encoded to sRGB.
constexpr const char* kLitVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 model;
uniform mat3 normal_matrix;
uniform mat4 view_projection;
uniform mat4 light_view_projection;
out vec3 world_position;
out vec3 world_normal;
out vec4 light_position;
void main() {
  vec4 w = model * vec4(position, 1.0);
  world_position = w.xyz;
  world_normal = normal_matrix * normal;
  light_position = light_view_projection * w;
  gl_Position = view_projection * w;
}
)";
// Per-fragment work dominates the frame on llvmpipe (every sample of 4x MSAA runs through it), so
// the shader is kept lean: the base colour arrives already linear (converted once per draw on
// the CPU), the shadow map's texel size is a constant (SHADOW_MAP_SIZE, defined by
// lit_fragment_source()), and the PCF is four bilinear comparison
// taps on a 2x2 grid one texel apart (each tap blends 2x2 texels, so the kernel still spans
// the 3x3 texels of the former nine taps, with smoother weights).
constexpr const char* kLitFragment = R"(
in vec3 world_position;
in vec3 world_normal;
in vec4 light_position;
uniform vec3 linear_colour;
uniform vec3 light_direction;
uniform vec3 eye;
uniform sampler2DShadow shadow_map;
out vec4 fragment;
vec3 to_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
float lit_fraction(float n_dot_l) {
  vec3 p = light_position.xyz / light_position.w * 0.5 + 0.5;
  if (p.x < 0.0 || p.x > 1.0 || p.y < 0.0 || p.y > 1.0 || p.z > 1.0) return 1.0;
  float z = p.z - mix(0.0015, 0.0004, n_dot_l);
  vec2 d = vec2(0.5 / float(SHADOW_MAP_SIZE));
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
  float specular = n_dot_l > 0.0 ? pow(max(dot(n, h), 0.0), 64.0) : 0.0;
  vec3 c = linear_colour * (0.25 + 0.85 * n_dot_l * lit) + vec3(0.15 * specular * lit);
  fragment = vec4(to_srgb(c), 1.0);
}
)";

// The lit fragment shader's full source, with the shadow map's size as a constant.
std::string lit_fragment_source() {
  return "#version 330 core\n#define SHADOW_MAP_SIZE " + std::to_string(kShadowMapSize) + "\n" +
         kLitFragment;
}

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

// A mesh on the GPU with its bounds in its own frame.
struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei index_count = 0;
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

// Uploads `data`.
GpuMesh upload(const GlApi& gl, const MeshData& data) {
  GpuMesh mesh;
  mesh.min = Eigen::Vector3d::Constant(INFINITY);
  mesh.max = Eigen::Vector3d::Constant(-INFINITY);
  for (std::size_t i = 0; i < data.vertices.size(); i += 6) {
    const Eigen::Vector3d p(data.vertices[i], data.vertices[i + 1], data.vertices[i + 2]);
    mesh.min = mesh.min.cwiseMin(p);
    mesh.max = mesh.max.cwiseMax(p);
  }
  gl.GenVertexArrays(1, &mesh.vao);
  gl.BindVertexArray(mesh.vao);
  gl.GenBuffers(1, &mesh.vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, mesh.vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.vertices.size() * sizeof(float)),
                data.vertices.data(), GL_STATIC_DRAW);
  gl.GenBuffers(1, &mesh.ebo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh.ebo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                static_cast<GLsizeiptr>(data.indices.size() * sizeof(unsigned)),
                data.indices.data(), GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                         reinterpret_cast<void*>(3 * sizeof(float)));
  gl.BindVertexArray(0);
  mesh.index_count = static_cast<GLsizei>(data.indices.size());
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

// ---------------------------------------------------------------------------------------------
// Resources
// ---------------------------------------------------------------------------------------------

struct SceneRenderer::Resources {
  GLuint shadow_program = 0, lit_program = 0;
  GLint shadow_mvp = -1;
  GLint model = -1, normal_matrix = -1, view_projection = -1, light_view_projection = -1;
  GLint linear_colour = -1, light_direction = -1, eye = -1, shadow_map = -1;
  GpuMesh box, cylinder, sphere;
  std::unordered_map<std::string, GpuMesh> meshes;  // by path
  GLuint shadow_fbo = 0, shadow_texture = 0;
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0;
  GLuint resolve_fbo = 0, resolve_colour = 0;
  int width = 0, height = 0, samples = 0;  // of the current colour framebuffers
};

SceneRenderer::SceneRenderer()
    : context_(std::make_unique<OsmesaContext>(16, 16)), resources_(std::make_unique<Resources>()) {
  const GlApi& gl = context_->gl();
  Resources& r = *resources_;
  r.shadow_program = link(gl, kShadowVertex, kShadowFragment);
  r.shadow_mvp = gl.GetUniformLocation(r.shadow_program, "light_mvp");
  r.lit_program = link(gl, kLitVertex, lit_fragment_source().c_str());
  r.model = gl.GetUniformLocation(r.lit_program, "model");
  r.normal_matrix = gl.GetUniformLocation(r.lit_program, "normal_matrix");
  r.view_projection = gl.GetUniformLocation(r.lit_program, "view_projection");
  r.light_view_projection = gl.GetUniformLocation(r.lit_program, "light_view_projection");
  r.linear_colour = gl.GetUniformLocation(r.lit_program, "linear_colour");
  r.light_direction = gl.GetUniformLocation(r.lit_program, "light_direction");
  r.eye = gl.GetUniformLocation(r.lit_program, "eye");
  r.shadow_map = gl.GetUniformLocation(r.lit_program, "shadow_map");
  r.box = upload(gl, unit_box());
  r.cylinder = upload(gl, unit_cylinder());
  r.sphere = upload(gl, unit_sphere());

  GLint max_renderbuffer = 0, max_samples = 0;
  gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_renderbuffer);
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  max_size_ = std::min(16384, static_cast<int>(max_renderbuffer));
  r.samples = std::clamp(static_cast<int>(max_samples), 0, kSamples);

  // The shadow map: a depth texture compared in the shader (hardware PCF).
  gl.GenTextures(1, &r.shadow_texture);
  gl.BindTexture(GL_TEXTURE_2D, r.shadow_texture);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, kShadowMapSize, kShadowMapSize, 0,
                GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  gl.GenFramebuffers(1, &r.shadow_fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, r.shadow_fbo);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r.shadow_texture, 0);
  gl.DrawBuffer(GL_NONE);
  gl.ReadBuffer(GL_NONE);
  check_framebuffer(gl, GL_FRAMEBUFFER, "shadow map");
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
}

SceneRenderer::~SceneRenderer() = default;  // destroying the context frees its GL objects

Image SceneRenderer::render(const sim::SceneSnapshot& snapshot, const Camera& camera, int width,
                            int height) {
  if (width < 1 || height < 1 || width > max_size_ || height > max_size_)
    throw std::invalid_argument("render: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " outside 1x1 to " +
                                std::to_string(max_size_) + "x" + std::to_string(max_size_));
  context_->make_current();
  const GlApi& gl = context_->gl();
  Resources& r = *resources_;

  // Colour framebuffers of this size (multisampled, and the resolved one to read back).
  if (width != r.width || height != r.height) {
    if (r.msaa_fbo) {
      gl.DeleteFramebuffers(1, &r.msaa_fbo);
      gl.DeleteRenderbuffers(1, &r.msaa_colour);
      gl.DeleteRenderbuffers(1, &r.msaa_depth);
      gl.DeleteFramebuffers(1, &r.resolve_fbo);
      gl.DeleteRenderbuffers(1, &r.resolve_colour);
    }
    gl.GenRenderbuffers(1, &r.msaa_colour);
    gl.BindRenderbuffer(GL_RENDERBUFFER, r.msaa_colour);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, r.samples, GL_RGBA8, width, height);
    gl.GenRenderbuffers(1, &r.msaa_depth);
    gl.BindRenderbuffer(GL_RENDERBUFFER, r.msaa_depth);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, r.samples, GL_DEPTH_COMPONENT24, width,
                                      height);
    gl.GenFramebuffers(1, &r.msaa_fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, r.msaa_fbo);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                               r.msaa_colour);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r.msaa_depth);
    check_framebuffer(gl, GL_FRAMEBUFFER, "multisampled colour");
    gl.GenRenderbuffers(1, &r.resolve_colour);
    gl.BindRenderbuffer(GL_RENDERBUFFER, r.resolve_colour);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, width, height);
    gl.GenFramebuffers(1, &r.resolve_fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, r.resolve_fbo);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                               r.resolve_colour);
    check_framebuffer(gl, GL_FRAMEBUFFER, "resolved colour");
    r.width = width;
    r.height = height;
  }

  // The mesh and model matrix (mesh frame to world) of every visual; meshes load once.
  struct Draw {
    const GpuMesh* mesh;
    Eigen::Matrix4d model;
    Eigen::Matrix3f normal_matrix;
    Eigen::Vector3f linear_colour;  // the visual's sRGB colour in linear light
  };
  std::vector<Draw> draws;
  draws.reserve(snapshot.visuals.size());
  Eigen::Vector3d scene_min = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d scene_max = Eigen::Vector3d::Constant(-INFINITY);
  for (const sim::SceneVisual& visual : snapshot.visuals) {
    const GpuMesh* mesh = nullptr;
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();
    switch (visual.kind) {
      case sim::SceneVisual::Kind::kMesh: {
        auto it = r.meshes.find(visual.mesh_path);
        if (it == r.meshes.end())
          it = r.meshes.emplace(visual.mesh_path, upload(gl, load_mesh_file(visual.mesh_path)))
                   .first;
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
    draws.push_back(draw);
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p_M((corner & 1) ? mesh->max.x() : mesh->min.x(),
                                (corner & 2) ? mesh->max.y() : mesh->min.y(),
                                (corner & 4) ? mesh->max.z() : mesh->min.z());
      const Eigen::Vector3d p_W = (draw.model * p_M.homogeneous()).head<3>();
      scene_min = scene_min.cwiseMin(p_W);
      scene_max = scene_max.cwiseMax(p_W);
    }
  }

  // The light: a directional light from above, slightly from the robot's front left. Its
  // orthographic view is the box of the scene's bounds in light space (with a small margin),
  // which puts the shadow map's texels where the scene is.
  const Eigen::Vector3d towards_light = Eigen::Vector3d(0.35, 0.25, 1.0).normalized();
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
    const Eigen::Vector3d p_L = (light_view * (draws.empty() ? centre : p_W).homogeneous()).head<3>();
    light_min = light_min.cwiseMin(p_L);
    light_max = light_max.cwiseMax(p_L);
  }
  const double margin = 0.01 * radius;
  light_min.array() -= margin;
  light_max.array() += margin;
  const Eigen::Matrix4d light_view_projection =
      orthographic(light_min.x(), light_max.x(), light_min.y(), light_max.y(), -light_max.z(),
                   -light_min.z()) *
      light_view;

  gl.Enable(GL_DEPTH_TEST);
  gl.Disable(GL_CULL_FACE);

  // Pass 1: depth from the light.
  gl.BindFramebuffer(GL_FRAMEBUFFER, r.shadow_fbo);
  gl.Viewport(0, 0, kShadowMapSize, kShadowMapSize);
  gl.Clear(GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(1.5f, 2.0f);
  gl.UseProgram(r.shadow_program);
  for (const Draw& draw : draws) {
    const Eigen::Matrix4f mvp = to_float(light_view_projection * draw.model);
    gl.UniformMatrix4fv(r.shadow_mvp, 1, GL_FALSE, mvp.data());
    gl.BindVertexArray(draw.mesh->vao);
    gl.DrawElements(GL_TRIANGLES, draw.mesh->index_count, GL_UNSIGNED_INT, nullptr);
  }
  gl.Disable(GL_POLYGON_OFFSET_FILL);

  // Pass 2: lit, multisampled.
  gl.BindFramebuffer(GL_FRAMEBUFFER, r.msaa_fbo);
  gl.Viewport(0, 0, width, height);
  gl.ClearColor(kBackground[0], kBackground[1], kBackground[2], 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.UseProgram(r.lit_program);
  const Eigen::Matrix4f view_projection = to_float(
      camera.projection_matrix(static_cast<double>(width) / height) * camera.view_matrix());
  const Eigen::Matrix4f light_matrix = to_float(light_view_projection);
  const Eigen::Vector3f light_direction = towards_light.cast<float>();
  const Eigen::Vector3f eye = camera.eye().cast<float>();
  gl.UniformMatrix4fv(r.view_projection, 1, GL_FALSE, view_projection.data());
  gl.UniformMatrix4fv(r.light_view_projection, 1, GL_FALSE, light_matrix.data());
  gl.Uniform3fv(r.light_direction, 1, light_direction.data());
  gl.Uniform3fv(r.eye, 1, eye.data());
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, r.shadow_texture);
  gl.Uniform1i(r.shadow_map, 0);
  for (const Draw& draw : draws) {
    const Eigen::Matrix4f model = to_float(draw.model);
    gl.UniformMatrix4fv(r.model, 1, GL_FALSE, model.data());
    gl.UniformMatrix3fv(r.normal_matrix, 1, GL_FALSE, draw.normal_matrix.data());
    gl.Uniform3fv(r.linear_colour, 1, draw.linear_colour.data());
    gl.BindVertexArray(draw.mesh->vao);
    gl.DrawElements(GL_TRIANGLES, draw.mesh->index_count, GL_UNSIGNED_INT, nullptr);
  }
  gl.BindVertexArray(0);

  // Resolve the samples and read back, flipping rows (GL's row 0 is the bottom).
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, r.msaa_fbo);
  gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, r.resolve_fbo);
  gl.BlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, r.resolve_fbo);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  const GLenum error = gl.GetError();
  if (error != GL_NO_ERROR)
    throw std::runtime_error("render: OpenGL error " + std::to_string(error));

  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* source = rgba.data() + static_cast<std::size_t>(height - 1 - y) * width * 4;
    std::uint8_t* target = image.pixel(0, y);
    for (int x = 0; x < width; ++x) {
      target[3 * x] = source[4 * x];
      target[3 * x + 1] = source[4 * x + 1];
      target[3 * x + 2] = source[4 * x + 2];
    }
  }
  return image;
}

Image render_snapshot(const sim::SceneSnapshot& snapshot, const Camera& camera, int width,
                      int height) {
  SceneRenderer renderer;
  return renderer.render(snapshot, camera, width, height);
}

}  // namespace nsr::render
