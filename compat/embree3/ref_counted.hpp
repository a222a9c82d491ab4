// Reference counts for API objects (doc/src/api/rtcRetain*.md): a handle
// starts with one reference; the object is deleted when the last one is
// released. Objects that other objects use (a buffer bound to a geometry, a
// geometry attached to a scene, the device of everything) are retained by
// their user, so releasing a handle early is always safe.
#pragma once

#include <atomic>
#include <cstdint>

namespace rtaccel::embree3 {

class RefCounted {
 public:
  RefCounted() = default;
  RefCounted(const RefCounted&) = delete;
  RefCounted& operator=(const RefCounted&) = delete;
  virtual ~RefCounted() = default;

  void retain() { refs_.fetch_add(1, std::memory_order_relaxed); }
  void release() {
    if (refs_.fetch_sub(1, std::memory_order_acq_rel) == 1) delete this;
  }

 private:
  std::atomic<std::int64_t> refs_{1};
};

// A counted reference held by one object to another.
template <class T>
class Ref {
 public:
  Ref() = default;
  explicit Ref(T* object) : object_(object) { if (object_) object_->retain(); }
  Ref(const Ref& other) : Ref(other.object_) {}
  Ref(Ref&& other) noexcept : object_(other.object_) { other.object_ = nullptr; }
  Ref& operator=(Ref other) noexcept {
    T* old = object_;
    object_ = other.object_;
    other.object_ = old;
    return *this;
  }
  ~Ref() { if (object_) object_->release(); }

  T* get() const { return object_; }
  T* operator->() const { return object_; }
  T& operator*() const { return *object_; }
  explicit operator bool() const { return object_ != nullptr; }

 private:
  T* object_ = nullptr;
};

}  // namespace rtaccel::embree3
