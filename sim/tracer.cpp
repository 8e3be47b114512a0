#include "stepmap/sim/tracer.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <numbers>
#include <thread>
#include <vector>

namespace stepmap::sim {

namespace {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<unsigned, 3>> triangles;

  void quad(unsigned a, unsigned b, unsigned c, unsigned d) {
    triangles.push_back({a, b, c});
    triangles.push_back({a, c, d});
  }
};

void add_box(Mesh& m, const Pose& T, const Primitive& p) {
  const auto base = static_cast<unsigned>(m.vertices.size());
  const Eigen::Vector3d h(p.size.x() / 2, p.size.y() / 2, 0);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d local(p.centre.x() + ((k & 1) ? h.x() : -h.x()),
                                p.centre.y() + ((k & 2) ? h.y() : -h.y()),
                                p.centre.z() + ((k & 4) ? p.size.z() : 0.0));
    m.vertices.push_back((T * local).cast<float>());
  }
  // Faces (orientation does not matter: normals are flipped towards the ray).
  m.quad(base + 0, base + 1, base + 3, base + 2);  // bottom
  m.quad(base + 4, base + 5, base + 7, base + 6);  // top
  m.quad(base + 0, base + 1, base + 5, base + 4);  // -y
  m.quad(base + 2, base + 3, base + 7, base + 6);  // +y
  m.quad(base + 0, base + 2, base + 6, base + 4);  // -x
  m.quad(base + 1, base + 3, base + 7, base + 5);  // +x
}

void add_cylinder(Mesh& m, const Pose& T, const Primitive& p, int sides = 48) {
  const auto base = static_cast<unsigned>(m.vertices.size());
  const double r = p.size.x();
  for (int k = 0; k < sides; ++k) {
    const double a = 2 * std::numbers::pi * k / sides;
    for (double z : {0.0, p.size.z()}) {
      m.vertices.push_back((T * Eigen::Vector3d(p.centre.x() + r * std::cos(a),
                                                p.centre.y() + r * std::sin(a), p.centre.z() + z))
                               .cast<float>());
    }
  }
  const auto centre_bottom = static_cast<unsigned>(m.vertices.size());
  m.vertices.push_back((T * p.centre).cast<float>());
  m.vertices.push_back((T * (p.centre + Eigen::Vector3d(0, 0, p.size.z()))).cast<float>());
  for (int k = 0; k < sides; ++k) {
    const unsigned a = base + 2 * static_cast<unsigned>(k),
                   b = base + 2 * static_cast<unsigned>((k + 1) % sides);
    m.quad(a, b, b + 1, a + 1);
    m.triangles.push_back({centre_bottom, a, b});
    m.triangles.push_back({centre_bottom + 1, a + 1, b + 1});
  }
}

void add_sphere(Mesh& m, const Pose& T, const Primitive& p, int rings = 16, int segments = 32) {
  const auto base = static_cast<unsigned>(m.vertices.size());
  const double r = p.size.x();
  const Eigen::Vector3d c = p.centre + Eigen::Vector3d(0, 0, r);
  for (int i = 0; i <= rings; ++i) {
    const double phi = std::numbers::pi * i / rings;
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * std::numbers::pi * k / segments;
      const Eigen::Vector3d v = c + r * Eigen::Vector3d(std::sin(phi) * std::cos(a),
                                                        std::sin(phi) * std::sin(a), std::cos(phi));
      m.vertices.push_back((T * v).cast<float>());
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int k = 0; k < segments; ++k) {
      const unsigned a = base + static_cast<unsigned>(i * segments + k);
      const unsigned b = base + static_cast<unsigned>(i * segments + (k + 1) % segments);
      m.quad(a, b, b + static_cast<unsigned>(segments), a + static_cast<unsigned>(segments));
    }
  }
}

}  // namespace

struct TracedScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<int> object_of_geometry;  // geometry id -> object index (kFloorId for 0)
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

TracedScene::TracedScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TracedScene::TracedScene(TracedScene&&) noexcept = default;
TracedScene& TracedScene::operator=(TracedScene&&) noexcept = default;
TracedScene::~TracedScene() = default;

Result<TracedScene> TracedScene::build(const Scene& scene, double t,
                                       std::span<const OrientedBox> robot_body) {
  auto impl = std::make_unique<Impl>();
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device)
    return make_error("Embree: cannot create a device (error " +
                      std::to_string(rtcGetDeviceError(nullptr)) + ")");
  impl->scene = rtcNewScene(impl->device);
  std::size_t triangles = 0;
  auto attach = [&](const Mesh& mesh, int object) {
    RTCGeometry g = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      v[3 * i] = mesh.vertices[i].x();
      v[3 * i + 1] = mesh.vertices[i].y();
      v[3 * i + 2] = mesh.vertices[i].z();
    }
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                mesh.triangles.size()));
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k)
        idx[3 * i + static_cast<std::size_t>(k)] = mesh.triangles[i][static_cast<std::size_t>(k)];
    }
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(impl->scene, g);
    rtcReleaseGeometry(g);
    if (impl->object_of_geometry.size() <= id) impl->object_of_geometry.resize(id + 1, kMissId);
    impl->object_of_geometry[id] = object;
    triangles += mesh.triangles.size();
  };
  // The floor: the area plus a wide margin, so cameras near the edge see floor, not sky.
  {
    Mesh floor;
    const float hx = static_cast<float>(scene.area_x / 2 + 20),
                hy = static_cast<float>(scene.area_y / 2 + 20);
    floor.vertices = {{-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}};
    floor.quad(0, 1, 2, 3);
    attach(floor, kFloorId);
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const Pose T = object_transform(o, t);
    Mesh mesh;
    for (const Primitive& p : o.parts) {
      switch (p.kind) {
        case PrimitiveKind::kBox:
          add_box(mesh, T, p);
          break;
        case PrimitiveKind::kCylinder:
          add_cylinder(mesh, T, p);
          break;
        case PrimitiveKind::kSphere:
          add_sphere(mesh, T, p);
          break;
      }
    }
    attach(mesh, static_cast<int>(i));
  }
  if (!robot_body.empty()) {
    // The body and its dark head markers as two meshes, so hits tell them apart.
    Mesh body, markers;
    for (const OrientedBox& b : robot_body) {
      Pose T = b.T_world_box;
      T.translation() -=
          T.linear() * Eigen::Vector3d(0, 0, b.size.z() / 2);  // add_box: bottom face
      add_box(b.marker ? markers : body, T,
              Primitive{PrimitiveKind::kBox, Eigen::Vector3d::Zero(), b.size});
    }
    attach(body, kRobotId);
    if (!markers.vertices.empty()) attach(markers, kRobotMarkerId);
  }
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);
  rtcCommitScene(impl->scene);
  if (const RTCError e = rtcGetDeviceError(impl->device); e != RTC_ERROR_NONE) {
    return make_error("Embree: scene build failed (error " + std::to_string(static_cast<int>(e)) +
                      ")");
  }
  TracedScene traced(std::move(impl));
  traced.scene_ = scene;
  traced.time_ = t;
  traced.triangles_ = triangles;
  return traced;
}

namespace {

// Traces up to 16 rays given by index (lanes past `n` are masked off).
void trace_packet(RTCScene scene, RTCIntersectContext& context, std::span<const Ray> rays,
                  std::span<Hit> hits, const std::size_t* index, std::size_t n,
                  const std::vector<int>& object_of_geometry) {
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[16];
  for (std::size_t k = 0; k < 16; ++k) {
    const Ray& r = rays[index[std::min(k, n - 1)]];
    valid[k] = k < n ? -1 : 0;
    packet.ray.org_x[k] = r.origin.x();
    packet.ray.org_y[k] = r.origin.y();
    packet.ray.org_z[k] = r.origin.z();
    packet.ray.dir_x[k] = r.direction.x();
    packet.ray.dir_y[k] = r.direction.y();
    packet.ray.dir_z[k] = r.direction.z();
    packet.ray.tnear[k] = 0.0f;
    packet.ray.tfar[k] = r.tfar;
    packet.ray.time[k] = 0.0f;
    packet.ray.mask[k] = 0xFFFFFFFFu;  // Debian's Embree has ray masks on: mask 0 hits nothing
    packet.ray.id[k] = static_cast<unsigned>(k);
    packet.ray.flags[k] = 0;
    packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, scene, &context, &packet);
  for (std::size_t k = 0; k < n; ++k) {
    Hit& h = hits[index[k]];
    if (packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
      h = Hit{};
      continue;
    }
    h.t = packet.ray.tfar[k];
    h.object = object_of_geometry[packet.hit.geomID[k]];
    Eigen::Vector3f n3(packet.hit.Ng_x[k], packet.hit.Ng_y[k], packet.hit.Ng_z[k]);
    n3.normalize();
    if (n3.dot(rays[index[k]].direction) > 0) n3 = -n3;
    h.normal = n3;
  }
}

RTCIntersectContext coherent_context() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  return context;
}

}  // namespace

void TracedScene::trace(std::span<const Ray> rays, std::span<Hit> hits) const {
  RTCIntersectContext context = coherent_context();
  std::size_t index[16];
  for (std::size_t start = 0; start < rays.size(); start += 16) {
    const std::size_t n = std::min<std::size_t>(16, rays.size() - start);
    for (std::size_t k = 0; k < n; ++k) index[k] = start + k;
    trace_packet(impl_->scene, context, rays, hits, index, n, impl_->object_of_geometry);
  }
}

void TracedScene::trace_image(std::span<const Ray> rays, std::span<Hit> hits,
                              std::size_t width) const {
  RTCIntersectContext context = coherent_context();
  const std::size_t rows = rays.size() / width;
  std::size_t index[16];
  for (std::size_t row = 0; row < rows; row += 4) {
    for (std::size_t col = 0; col < width; col += 4) {
      std::size_t n = 0;
      for (std::size_t dy = 0; dy < 4 && row + dy < rows; ++dy) {
        for (std::size_t dx = 0; dx < 4 && col + dx < width; ++dx)
          index[n++] = (row + dy) * width + col + dx;
      }
      trace_packet(impl_->scene, context, rays, hits, index, n, impl_->object_of_geometry);
    }
  }
}

void TracedScene::trace_single(std::span<const Ray> rays, std::span<Hit> hits) const {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Ray& r = rays[i];
    RTCRayHit rh;
    rh.ray.org_x = r.origin.x();
    rh.ray.org_y = r.origin.y();
    rh.ray.org_z = r.origin.z();
    rh.ray.dir_x = r.direction.x();
    rh.ray.dir_y = r.direction.y();
    rh.ray.dir_z = r.direction.z();
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = r.tfar;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &context, &rh);
    Hit& h = hits[i];
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
      h = Hit{};
      continue;
    }
    h.t = rh.ray.tfar;
    h.object = impl_->object_of_geometry[rh.hit.geomID];
    Eigen::Vector3f n3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    n3.normalize();
    if (n3.dot(r.direction) > 0) n3 = -n3;
    h.normal = n3;
  }
}

Colour TracedScene::colour_at(const Hit& hit, const Eigen::Vector3f& p) const {
  if (hit.object >= 0) return scene_.objects[static_cast<std::size_t>(hit.object)].colour;
  if (hit.object == kRobotId) return Colour{150, 160, 185};
  if (hit.object == kRobotMarkerId) return Colour{28, 28, 30};  // matt black tape
  const FloorLook& f = scene_.floor;
  if (f.tile <= 0) return f.colour;
  const auto a =
      static_cast<long>(std::floor(p.x() / f.tile)) + static_cast<long>(std::floor(p.y() / f.tile));
  return (a % 2 == 0) ? f.colour : f.tile_colour;
}

double TracedScene::reflectivity_at(const Hit& hit) const {
  if (hit.object >= 0) return scene_.objects[static_cast<std::size_t>(hit.object)].reflectivity;
  if (hit.object == kRobotId) return 0.5;
  if (hit.object == kRobotMarkerId) return 0.1;
  return scene_.floor.reflectivity;
}

}  // namespace stepmap::sim
