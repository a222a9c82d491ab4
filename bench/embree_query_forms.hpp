// Embree's packet and stream queries over a batch of rtaccel rays, split
// over threads as every bench tracer splits (ray_split.hpp): per task,
// packets of 8 or 16 consecutive rays (the last one of a task masked to its
// live lanes), or streams of at most kRaysPerTask rays. Their answers come
// back as the one-ray query's (embree_common.hpp) do: `to_hit(t, primID, u,
// v)` makes rtaccel's Hit, and a shadow ray is occluded when Embree set its
// tfar to -inf. Included only by files compiled with Embree.
#pragma once

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "bench/embree_common.hpp"
#include "bench/ray_split.hpp"
#include "rtaccel/geometry.hpp"

namespace rtaccel::bench::embree {

// Embree's types and calls for a packet of N rays.
template <int N>
struct PacketApi;

template <>
struct PacketApi<8> {
  using Rays = RTCRay8;
  using RayHits = RTCRayHit8;
  static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* context, RayHits* packet) {
    rtcIntersect8(valid, scene, context, packet);
  }
  static void occluded(const int* valid, RTCScene scene, RTCIntersectContext* context, Rays* packet) {
    rtcOccluded8(valid, scene, context, packet);
  }
};

template <>
struct PacketApi<16> {
  using Rays = RTCRay16;
  using RayHits = RTCRayHit16;
  static void intersect(const int* valid, RTCScene scene, RTCIntersectContext* context, RayHits* packet) {
    rtcIntersect16(valid, scene, context, packet);
  }
  static void occluded(const int* valid, RTCScene scene, RTCIntersectContext* context, Rays* packet) {
    rtcOccluded16(valid, scene, context, packet);
  }
};

// One lane of a packet, as set_ray fills an RTCRay.
template <class Rays>
void set_lane(Rays& out, int lane, const Ray& ray) {
  out.org_x[lane] = ray.org.x;
  out.org_y[lane] = ray.org.y;
  out.org_z[lane] = ray.org.z;
  out.tnear[lane] = ray.tmin;
  out.dir_x[lane] = ray.dir.x;
  out.dir_y[lane] = ray.dir.y;
  out.dir_z[lane] = ray.dir.z;
  out.time[lane] = 0.0f;
  out.tfar[lane] = ray.tmax;
  out.mask[lane] = 0xFFFFFFFFu;
  out.id[lane] = 0;
  out.flags[lane] = 0;
}

// Fills the packet from rays[first, first + live) and marks those lanes
// valid; the others repeat the first ray (so every lane holds finite
// numbers) and are masked off.
template <int N, class Rays>
void fill_packet(Rays& packet, int (&valid)[N], std::span<const Ray> rays, std::size_t first, std::size_t live) {
  for (int lane = 0; lane < N; ++lane) {
    const bool is_live = std::size_t(lane) < live;
    valid[lane] = is_live ? -1 : 0;
    set_lane(packet, lane, rays[is_live ? first + std::size_t(lane) : first]);
  }
}

template <int N, class ToHit>
void intersect_packets(RTCScene scene, unsigned threads, std::span<const Ray> rays, std::span<Hit> hits,
                       ToHit&& to_hit) {
  check_sizes(rays.size(), hits.size());
  for_each_ray(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    typename PacketApi<N>::RayHits packet;
    alignas(64) int valid[N];
    for (std::size_t first = begin; first < end; first += N) {
      const std::size_t live = std::min<std::size_t>(N, end - first);
      fill_packet<N>(packet.ray, valid, rays, first, live);
      for (int lane = 0; lane < N; ++lane) {
        packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.primID[lane] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
      }
      PacketApi<N>::intersect(valid, scene, &context, &packet);
      for (std::size_t lane = 0; lane < live; ++lane) {
        hits[first + lane] = packet.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID
                                 ? Hit{}
                                 : to_hit(packet.ray.tfar[lane], packet.hit.primID[lane], packet.hit.u[lane],
                                          packet.hit.v[lane]);
      }
    }
  });
}

template <int N>
void occluded_packets(RTCScene scene, unsigned threads, std::span<const Ray> rays, std::span<std::uint8_t> occluded) {
  check_sizes(rays.size(), occluded.size());
  for_each_ray(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    typename PacketApi<N>::Rays packet;
    alignas(64) int valid[N];
    for (std::size_t first = begin; first < end; first += N) {
      const std::size_t live = std::min<std::size_t>(N, end - first);
      fill_packet<N>(packet, valid, rays, first, live);
      PacketApi<N>::occluded(valid, scene, &context, &packet);
      for (std::size_t lane = 0; lane < live; ++lane) {
        occluded[first + lane] = packet.tfar[lane] == -std::numeric_limits<float>::infinity() ? 1 : 0;
      }
    }
  });
}

// The stream of one call: at most a task's rays, so a one-thread batch is
// streamed in the same pieces as a parallel one.
inline constexpr std::size_t kStreamRays = kRaysPerTask;

template <class ToHit>
void intersect_stream(RTCScene scene, RTCIntersectContextFlags flags, unsigned threads, std::span<const Ray> rays,
                      std::span<Hit> hits, ToHit&& to_hit) {
  check_sizes(rays.size(), hits.size());
  for_each_ray(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    std::array<RTCRayHit, kStreamRays> stream;
    for (std::size_t first = begin; first < end; first += kStreamRays) {
      const std::size_t count = std::min(kStreamRays, end - first);
      for (std::size_t i = 0; i < count; ++i) {
        set_ray(stream[i].ray, rays[first + i]);
        stream[i].hit.geomID = RTC_INVALID_GEOMETRY_ID;
        stream[i].hit.primID = RTC_INVALID_GEOMETRY_ID;
        stream[i].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect1M(scene, &context, stream.data(), unsigned(count), sizeof(RTCRayHit));
      for (std::size_t i = 0; i < count; ++i) {
        const RTCRayHit& answer = stream[i];
        hits[first + i] = answer.hit.geomID == RTC_INVALID_GEOMETRY_ID
                              ? Hit{}
                              : to_hit(answer.ray.tfar, answer.hit.primID, answer.hit.u, answer.hit.v);
      }
    }
  });
}

inline void occluded_stream(RTCScene scene, RTCIntersectContextFlags flags, unsigned threads,
                            std::span<const Ray> rays, std::span<std::uint8_t> occluded) {
  check_sizes(rays.size(), occluded.size());
  for_each_ray(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    std::array<RTCRay, kStreamRays> stream;
    for (std::size_t first = begin; first < end; first += kStreamRays) {
      const std::size_t count = std::min(kStreamRays, end - first);
      for (std::size_t i = 0; i < count; ++i) set_ray(stream[i], rays[first + i]);
      rtcOccluded1M(scene, &context, stream.data(), unsigned(count), sizeof(RTCRay));
      for (std::size_t i = 0; i < count; ++i) {
        occluded[first + i] = stream[i].tfar == -std::numeric_limits<float>::infinity() ? 1 : 0;
      }
    }
  });
}

}  // namespace rtaccel::bench::embree
