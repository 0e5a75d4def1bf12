#include "bare_embree.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "nde5d/raycast/scene.hpp"

namespace nde5d::bench {

struct BareEmbree::Impl {
  RTCDevice device = rtcNewDevice("verbose=0");
  RTCScene scene = rtcNewScene(device);
  const float* vertices = nullptr;
  const unsigned* indices = nullptr;
  ~Impl() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
};

BareEmbree::BareEmbree(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
  for (size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) t[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
  impl_->vertices = v;
  impl_->indices = t;
  rtcCommitGeometry(g);
  rtcAttachGeometry(impl_->scene, g);
  rtcReleaseGeometry(g);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcCommitScene(impl_->scene);
}

BareEmbree::~BareEmbree() = default;

std::pair<long, double> BareEmbree::cast_grid(const Eigen::Vector3d& corner,
                                              const Eigen::Vector3d& step_row,
                                              const Eigen::Vector3d& step_col,
                                              const Eigen::Vector3d& dir, int rows,
                                              int cols) const {
  const int tr = (rows + 3) / 4, tc = (cols + 3) / 4;
  tbb::combinable<std::pair<long, double>> total([] { return std::pair<long, double>{0, 0.0}; });
  tbb::parallel_for(tbb::blocked_range<int>(0, tr * tc, 8), [&](const tbb::blocked_range<int>& r) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    auto& acc = total.local();
    for (int tile = r.begin(); tile != r.end(); ++tile) {
      const int r0 = tile / tc * 4, c0 = tile % tc * 4;
      for (int lane = 0; lane < 16; ++lane) {
        const int row = r0 + lane / 4, col = c0 + lane % 4;
        valid[lane] = row < rows && col < cols ? -1 : 0;
        const Eigen::Vector3d o = corner + row * step_row + col * step_col;
        rh.ray.org_x[lane] = static_cast<float>(o.x());
        rh.ray.org_y[lane] = static_cast<float>(o.y());
        rh.ray.org_z[lane] = static_cast<float>(o.z());
        rh.ray.dir_x[lane] = static_cast<float>(dir.x());
        rh.ray.dir_y[lane] = static_cast<float>(dir.y());
        rh.ray.dir_z[lane] = static_cast<float>(dir.z());
        rh.ray.tnear[lane] = 0.0f;
        rh.ray.tfar[lane] = INFINITY;
        rh.ray.time[lane] = 0.0f;
        rh.ray.mask[lane] = 0xFFFFFFFFu;
        rh.ray.flags[lane] = 0;
        rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, impl_->scene, &ctx, &rh);
      for (int lane = 0; lane < 16; ++lane)
        if (valid[lane] && rh.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID) {
          ++acc.first;
          acc.second += rh.ray.tfar[lane];
        }
    }
  });
  return total.combine([](auto a, auto b) {
    return std::pair{a.first + b.first, a.second + b.second};
  });
}

std::pair<long, double> BareEmbree::closest_points(const std::vector<Eigen::Vector3d>& points,
                                                   double radius) const {
  struct Query {
    const Impl* s;
    Eigen::Vector3d p;
    double best;
    bool found;
  };
  auto visit = [](RTCPointQueryFunctionArguments* args) -> bool {
    auto* q = static_cast<Query*>(args->userPtr);
    const unsigned* t = q->s->indices + 3 * static_cast<size_t>(args->primID);
    const auto vertex = [&](unsigned i) {
      const float* v = q->s->vertices + 3 * static_cast<size_t>(i);
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
    const double d =
        (raycast::closest_point_on_triangle(q->p, vertex(t[0]), vertex(t[1]), vertex(t[2])) - q->p)
            .norm();
    if (d >= q->best) return false;
    q->best = d;
    q->found = true;
    args->query->radius = static_cast<float>(d);
    return true;
  };
  tbb::combinable<std::pair<long, double>> total([] { return std::pair<long, double>{0, 0.0}; });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 256), [&](const auto& r) {
    auto& acc = total.local();
    for (size_t i = r.begin(); i != r.end(); ++i) {
      Query q{impl_.get(), points[i], radius, false};
      alignas(16) RTCPointQuery query{};
      query.x = static_cast<float>(q.p.x());
      query.y = static_cast<float>(q.p.y());
      query.z = static_cast<float>(q.p.z());
      query.radius = static_cast<float>(radius);
      RTCPointQueryContext context;
      rtcInitPointQueryContext(&context);
      rtcPointQuery(impl_->scene, &query, &context, visit, &q);
      if (q.found) {
        ++acc.first;
        acc.second += q.best;
      }
    }
  });
  return total.combine([](auto a, auto b) {
    return std::pair{a.first + b.first, a.second + b.second};
  });
}

long BareEmbree::occluded(const std::vector<Eigen::Vector3d>& origins, const Eigen::Vector3d& dir,
                          double length) const {
  tbb::combinable<long> total([] { return 0L; });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, origins.size(), 256), [&](const auto& r) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    long& blocked = total.local();
    for (size_t i = r.begin(); i != r.end(); ++i) {
      RTCRay ray{};
      ray.org_x = static_cast<float>(origins[i].x());
      ray.org_y = static_cast<float>(origins[i].y());
      ray.org_z = static_cast<float>(origins[i].z());
      ray.dir_x = static_cast<float>(dir.x());
      ray.dir_y = static_cast<float>(dir.y());
      ray.dir_z = static_cast<float>(dir.z());
      ray.tnear = 0.0f;
      ray.tfar = static_cast<float>(length);
      ray.mask = 0xFFFFFFFFu;
      rtcOccluded1(impl_->scene, &ctx, &ray);
      blocked += ray.tfar == -INFINITY ? 1 : 0;
    }
  });
  return total.combine([](long a, long b) { return a + b; });
}

}  // namespace nde5d::bench
