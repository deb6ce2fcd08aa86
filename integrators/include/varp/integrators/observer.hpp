// A non-owning, type-erased reference to an observer bool(double t, const State& x) (the
// observer of concepts.hpp): one indirect call per accepted step, so that the schemes of a system
// are compiled once for every observer a study uses (flights, convergence, stability).
#pragma once

#include <concepts>
#include <memory>
#include <type_traits>

namespace varp {

template <class State>
class ObserverRef {
 public:
  template <class F>
    requires(!std::same_as<std::remove_cvref_t<F>, ObserverRef> &&
             std::is_invocable_r_v<bool, F&, double, const State&>)
  ObserverRef(F& f)  // NOLINT(google-explicit-constructor): a reference, like std::function_ref
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_([](void* o, double t, const State& x) { return static_cast<bool>((*static_cast<F*>(o))(t, x)); }) {}

  bool operator()(double t, const State& x) const { return call_(object_, t, x); }

 private:
  void* object_;
  bool (*call_)(void*, double, const State&);
};

}  // namespace varp
