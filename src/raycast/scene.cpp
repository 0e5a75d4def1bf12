#include "nde5d/raycast/scene.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "nde5d/core/error.hpp"

namespace nde5d::raycast {

namespace {

constexpr unsigned kAllMask = 0xFFFFFFFFu;  // this Embree build honours masks: 0 misses all
constexpr int kTile = 4;                    // 4 x 4 tiles = one 16-ray packet

void record_error(void* user, RTCError code, const char* message) {
  if (code == RTC_ERROR_NONE) return;
  auto* error = static_cast<std::string*>(user);
  if (error->empty()) *error = message ? message : "unknown Embree error";
}

void set_ray(RTCRayHit16& rh, int lane, const Eigen::Vector3d& org, const Eigen::Vector3d& dir,
             double t_max) {
  rh.ray.org_x[lane] = static_cast<float>(org.x());
  rh.ray.org_y[lane] = static_cast<float>(org.y());
  rh.ray.org_z[lane] = static_cast<float>(org.z());
  rh.ray.dir_x[lane] = static_cast<float>(dir.x());
  rh.ray.dir_y[lane] = static_cast<float>(dir.y());
  rh.ray.dir_z[lane] = static_cast<float>(dir.z());
  rh.ray.tnear[lane] = 0.0f;
  rh.ray.tfar[lane] = std::isinf(t_max) ? INFINITY : static_cast<float>(t_max);
  rh.ray.time[lane] = 0.0f;
  rh.ray.mask[lane] = kAllMask;
  rh.ray.flags[lane] = 0;
  rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
}

Hit get_hit(const RTCRayHit16& rh, int lane) {
  Hit h;
  if (rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) return h;
  h.t = rh.ray.tfar[lane];
  h.face = static_cast<int>(rh.hit.primID[lane]);
  h.u = rh.hit.u[lane];
  h.v = rh.hit.v[lane];
  return h;
}

}  // namespace

struct Scene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  const float* vertices = nullptr;  // owned by Embree's geometry buffer
  const unsigned* indices = nullptr;
  size_t triangles = 0;
  std::string error;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  [[nodiscard]] Eigen::Vector3d vertex(unsigned i) const {
    const size_t k = 3 * static_cast<size_t>(i);
    return {vertices[k], vertices[k + 1], vertices[k + 2]};
  }
};

Scene::Scene(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.device = rtcNewDevice("verbose=0");
  if (!s.device) throw InternalError("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(s.device, record_error, &s.error);
  s.scene = rtcNewScene(s.device);
  // ROBUST: rays that land exactly on shared edges or vertices (common for
  // grids over CAD meshes) must not slip through the crack.
  rtcSetSceneFlags(s.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_MEDIUM);

  if (!mesh.triangles.empty()) {  // an empty scene is valid and never hits
    RTCGeometry geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.vertices.size()));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.triangles.size()));
    if (!v || !idx) {
      rtcReleaseGeometry(geom);
      throw InternalError("Embree: cannot allocate buffers for " +
                          std::to_string(mesh.triangles.size()) + " triangles: " + s.error);
    }
    tbb::parallel_for(size_t{0}, mesh.vertices.size(), [&](size_t i) {
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
    });
    tbb::parallel_for(size_t{0}, mesh.triangles.size(), [&](size_t i) {
      for (int k = 0; k < 3; ++k) idx[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
    });
    rtcCommitGeometry(geom);
    rtcAttachGeometry(s.scene, geom);
    rtcReleaseGeometry(geom);  // the scene holds it
    s.vertices = v;
    s.indices = idx;
  }
  rtcCommitScene(s.scene);
  if (!s.error.empty()) throw InternalError("Embree: " + s.error);
  s.triangles = mesh.triangles.size();
}

Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

size_t Scene::triangle_count() const { return impl_->triangles; }

Hit Scene::intersect(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(ray.origin.x());
  rh.ray.org_y = static_cast<float>(ray.origin.y());
  rh.ray.org_z = static_cast<float>(ray.origin.z());
  rh.ray.dir_x = static_cast<float>(ray.direction.x());
  rh.ray.dir_y = static_cast<float>(ray.direction.y());
  rh.ray.dir_z = static_cast<float>(ray.direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::isinf(ray.t_max) ? INFINITY : static_cast<float>(ray.t_max);
  rh.ray.mask = kAllMask;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.t = rh.ray.tfar;
  h.face = static_cast<int>(rh.hit.primID);
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  return h;
}

void Scene::intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
  NDE5D_ASSERT(rays.size() == hits.size());
  const size_t packets = (rays.size() + 15) / 16;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, packets, 16), [&](const auto& range) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (size_t p = range.begin(); p != range.end(); ++p) {
      const size_t first = p * 16;
      for (int lane = 0; lane < 16; ++lane) {
        const size_t i = first + static_cast<size_t>(lane);
        valid[lane] = i < rays.size() ? -1 : 0;
        const Ray& r = rays[std::min(i, rays.size() - 1)];
        set_ray(rh, lane, r.origin, r.direction, r.t_max);
      }
      rtcIntersect16(valid, impl_->scene, &ctx, &rh);
      for (int lane = 0; lane < 16 && first + static_cast<size_t>(lane) < rays.size(); ++lane)
        hits[first + static_cast<size_t>(lane)] = get_hit(rh, lane);
    }
  });
}

void Scene::intersect_grid(const RayGrid& grid, std::span<Hit> hits) const {
  NDE5D_ASSERT(grid.rows >= 0 && grid.cols >= 0);
  NDE5D_ASSERT(hits.size() == static_cast<size_t>(grid.rows) * static_cast<size_t>(grid.cols));
  const int tile_rows = (grid.rows + kTile - 1) / kTile;
  const int tile_cols = (grid.cols + kTile - 1) / kTile;
  const size_t tiles = static_cast<size_t>(tile_rows) * static_cast<size_t>(tile_cols);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles, 8), [&](const auto& range) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (size_t t = range.begin(); t != range.end(); ++t) {
      const int r0 = static_cast<int>(t / static_cast<size_t>(tile_cols)) * kTile;
      const int c0 = static_cast<int>(t % static_cast<size_t>(tile_cols)) * kTile;
      for (int lane = 0; lane < 16; ++lane) {
        const int r = std::min(r0 + lane / kTile, grid.rows - 1);
        const int c = std::min(c0 + lane % kTile, grid.cols - 1);
        valid[lane] = (r0 + lane / kTile < grid.rows && c0 + lane % kTile < grid.cols) ? -1 : 0;
        set_ray(rh, lane, grid.corner + r * grid.step_row + c * grid.step_col, grid.direction,
                grid.t_max);
      }
      rtcIntersect16(valid, impl_->scene, &ctx, &rh);
      for (int lane = 0; lane < 16; ++lane) {
        if (!valid[lane]) continue;
        const size_t i = static_cast<size_t>(r0 + lane / kTile) * static_cast<size_t>(grid.cols) +
                         static_cast<size_t>(c0 + lane % kTile);
        hits[i] = get_hit(rh, lane);
      }
    }
  });
}

bool Scene::occluded(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin_m) const {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  if (length <= 2.0 * margin_m) return false;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray{};
  ray.org_x = static_cast<float>(a.x());
  ray.org_y = static_cast<float>(a.y());
  ray.org_z = static_cast<float>(a.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = static_cast<float>(margin_m / length);
  ray.tfar = static_cast<float>(1.0 - margin_m / length);
  ray.mask = kAllMask;
  rtcOccluded1(impl_->scene, &ctx, &ray);
  return ray.tfar == -INFINITY;
}

ClosestPoint Scene::closest_point(const Eigen::Vector3d& p, double max_distance_m) const {
  struct State {
    const Impl* scene;
    Eigen::Vector3d query;
    ClosestPoint best;
  } state{impl_.get(), p, {}};
  state.best.distance = max_distance_m;

  // Embree only walks the BVH; the callback measures each candidate triangle
  // and shrinks the search radius when it finds a nearer one.
  auto visit = [](RTCPointQueryFunctionArguments* args) -> bool {
    auto* st = static_cast<State*>(args->userPtr);
    const unsigned* tri = st->scene->indices + 3 * static_cast<size_t>(args->primID);
    const Eigen::Vector3d q = closest_point_on_triangle(
        st->query, st->scene->vertex(tri[0]), st->scene->vertex(tri[1]), st->scene->vertex(tri[2]));
    const double d = (q - st->query).norm();
    if (d >= st->best.distance && st->best.face >= 0) return false;
    if (d > args->query->radius) return false;
    st->best = {q, d, static_cast<int>(args->primID)};
    args->query->radius = static_cast<float>(d);
    return true;
  };

  alignas(16) RTCPointQuery query{};
  query.x = static_cast<float>(p.x());
  query.y = static_cast<float>(p.y());
  query.z = static_cast<float>(p.z());
  query.time = 0.0f;
  query.radius = std::isinf(max_distance_m) ? INFINITY : static_cast<float>(max_distance_m);
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, visit, &state);
  if (state.best.face < 0) return {};
  return state.best;
}

}  // namespace nde5d::raycast
