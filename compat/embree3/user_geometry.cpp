// User geometry: the rtcSetGeometryUser*/Bounds/Intersect/Occluded setters,
// the adapter from the core's UserGeometry callbacks to Embree's, and
// rtcFilterIntersection / rtcFilterOcclusion, which a callback calls to run
// the geometry's and the context's filters on a hit it found.
#include "user_geometry.hpp"

#include "errors.hpp"
#include "traverse_scene.hpp"

namespace rtaccel::embree3 {

RayQuery*& current_query() {
  thread_local RayQuery* query = nullptr;
  return query;
}

namespace {

// What the core callbacks keep of the geometry.
struct UserCallbacks {
  CoreGeometryInfo info;
  RTCBoundsFunction bounds = nullptr;
  void* bounds_user_data = nullptr;
};

RTCRayHit embree_ray(const Ray& ray, const RayQuery& q) {
  RTCRayHit rayhit{};
  rayhit.ray = {ray.org.x, ray.org.y, ray.org.z, ray.tmin, ray.dir.x, ray.dir.y, ray.dir.z, q.time,
                ray.tmax,  q.mask,    q.id,      q.flags};
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
  for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l) rayhit.hit.instID[l] = RTC_INVALID_GEOMETRY_ID;
  return rayhit;
}

// Keeps q.user_geometry for rtcFilter* while a callback runs.
class UserScope {
 public:
  UserScope(RayQuery& q, const CoreGeometryInfo& info) : q_(q), saved_(q.user_geometry) { q.user_geometry = &info; }
  ~UserScope() { q_.user_geometry = saved_; }
  UserScope(const UserScope&) = delete;
  UserScope& operator=(const UserScope&) = delete;

 private:
  RayQuery& q_;
  const CoreGeometryInfo* saved_;
};

bool user_intersect(const UserCallbacks& callbacks, const Ray& ray, std::uint32_t primitive, Hit& hit) {
  RayQuery* q = current_query();
  if (!q) return false;  // only the layer's queries reach user geometry
  RTCRayHit rayhit = embree_ray(ray, *q);
  int valid = -1;
  const RTCIntersectFunctionNArguments args{&valid,      callbacks.info.user_data,
                                            primitive,   q->context,
                                            reinterpret_cast<RTCRayHitN*>(&rayhit),
                                            1,           callbacks.info.embree_id};
  {
    const InstanceScope inside(q->context, hit.inst);
    const UserScope running(*q, callbacks.info);
    callbacks.info.user_intersect(&args);
  }
  // A callback reports a hit by writing the hit's geomID (and lowering tfar).
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rayhit.ray.tfar;
  hit.u = rayhit.hit.u;
  hit.v = rayhit.hit.v;
  Hit key = hit;
  key.prim = primitive;
  q->stash(key, rayhit.hit);
  return true;
}

bool user_occluded(const UserCallbacks& callbacks, const Ray& ray, std::uint32_t primitive) {
  RayQuery* q = current_query();
  if (!q || !callbacks.info.user_occluded) return false;
  RTCRay embree = embree_ray(ray, *q).ray;
  int valid = -1;
  const RTCOccludedFunctionNArguments args{&valid,    callbacks.info.user_data, primitive,
                                           q->context, reinterpret_cast<RTCRayN*>(&embree), 1,
                                           callbacks.info.embree_id};
  const UserScope running(*q, callbacks.info);
  callbacks.info.user_occluded(&args);
  // A callback reports occlusion by setting tfar to -inf.
  return embree.tfar < ray.tmin;
}

}  // namespace

UserGeometry make_user_geometry(const Geometry& g, unsigned embree_id) {
  auto callbacks = std::make_shared<UserCallbacks>();
  callbacks->info.embree_id = embree_id;
  callbacks->info.type = RTC_GEOMETRY_TYPE_USER;
  callbacks->info.user_data = g.user_data;
  callbacks->info.intersect_filter = g.intersect_filter;
  callbacks->info.occluded_filter = g.occluded_filter;
  callbacks->info.user_intersect = g.intersect_function;
  callbacks->info.user_occluded = g.occluded_function;
  callbacks->bounds = g.bounds_function;
  callbacks->bounds_user_data = g.bounds_user_data;
  UserGeometry user;
  user.primitive_count = g.user_primitive_count;
  user.bounds = [callbacks](std::uint32_t primitive) {
    RTCBounds box{};
    const RTCBoundsFunctionArguments args{
        callbacks->info.user_data ? callbacks->info.user_data : callbacks->bounds_user_data, primitive, 0, &box};
    callbacks->bounds(&args);
    Aabb result;
    result.extend({box.lower_x, box.lower_y, box.lower_z});
    result.extend({box.upper_x, box.upper_y, box.upper_z});
    return result;
  };
  user.intersect = [callbacks](const Ray& ray, std::uint32_t primitive, Hit& hit) {
    return user_intersect(*callbacks, ray, primitive, hit);
  };
  user.occluded = [callbacks](const Ray& ray, std::uint32_t primitive) {
    return user_occluded(*callbacks, ray, primitive);
  };
  return user;
}

}  // namespace rtaccel::embree3

using namespace rtaccel::embree3;

namespace {

template <class Body>
void with_user_geometry(RTCGeometry handle, const char* operation, Body&& body) {
  with_geometry(handle, [&](Geometry& g) {
    if (g.type != RTC_GEOMETRY_TYPE_USER)
      fail(RTC_ERROR_INVALID_OPERATION, std::string(operation) + ": geometry is not a user geometry");
    body(g);
    g.pending_topology = true;
  });
}

// The filters of the user geometry whose callback is running, then the
// context's (where the top scene allows context filters).
void run_user_filters(const RTCFilterFunctionNArguments* filter_args, bool closest) {
  RayQuery* q = current_query();
  if (!q || !q->user_geometry || !filter_args) return;
  const RTCFilterFunctionN filter = closest ? q->user_geometry->intersect_filter : q->user_geometry->occluded_filter;
  if (filter) filter(filter_args);
  if (q->context_filter && q->context->filter && filter_args->valid[0] != 0) q->context->filter(filter_args);
}

}  // namespace

RTC_API void rtcSetGeometryUserPrimitiveCount(RTCGeometry handle, unsigned int count) {
  with_user_geometry(handle, "rtcSetGeometryUserPrimitiveCount", [count](Geometry& g) { g.user_primitive_count = count; });
}

RTC_API void rtcSetGeometryBoundsFunction(RTCGeometry handle, RTCBoundsFunction bounds, void* user_ptr) {
  with_user_geometry(handle, "rtcSetGeometryBoundsFunction", [=](Geometry& g) {
    g.bounds_function = bounds;
    g.bounds_user_data = user_ptr;
  });
}

RTC_API void rtcSetGeometryIntersectFunction(RTCGeometry handle, RTCIntersectFunctionN intersect) {
  with_user_geometry(handle, "rtcSetGeometryIntersectFunction", [=](Geometry& g) { g.intersect_function = intersect; });
}

RTC_API void rtcSetGeometryOccludedFunction(RTCGeometry handle, RTCOccludedFunctionN occluded) {
  with_user_geometry(handle, "rtcSetGeometryOccludedFunction", [=](Geometry& g) { g.occluded_function = occluded; });
}

RTC_API void rtcFilterIntersection(const struct RTCIntersectFunctionNArguments*,
                                   const struct RTCFilterFunctionNArguments* filter_args) {
  run_user_filters(filter_args, true);
}

RTC_API void rtcFilterOcclusion(const struct RTCOccludedFunctionNArguments*,
                                const struct RTCFilterFunctionNArguments* filter_args) {
  run_user_filters(filter_args, false);
}
