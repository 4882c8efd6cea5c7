#pragma once
// The run-time contact model and contact events of a KernelSetup as template
// arguments, chosen once per step so that the pair loop is compiled for one
// law and one event treatment (no run-time branches on them inside it). The
// parallel law has no events to choose: check_contact_scheme admits only the
// plain scheme for it.

#include <shearbench/kernels/kernel.hpp>

namespace shearbench {

// Calls f.template operator()<Model, Events>() for setup's model and events.
template <class F>
decltype(auto) with_contact_law(const KernelSetup& setup, F&& f) {
  if (setup.model == ContactModel::parallel) {
    return f.template operator()<ContactModel::parallel, ContactEvents::touch>();
  }
  switch (setup.scheme.events) {
    case ContactEvents::step:
      return f.template operator()<ContactModel::series, ContactEvents::step>();
    case ContactEvents::corrected:
      return f.template operator()<ContactModel::series, ContactEvents::corrected>();
    case ContactEvents::touch:
      break;
  }
  return f.template operator()<ContactModel::series, ContactEvents::touch>();
}

// The same with the shear as a third argument: f.template operator()<Model,
// Events, Sheared>(), Sheared = (the box is sheared), so that an unsheared box
// runs a pair loop without Lees-Edwards images.
template <class F>
decltype(auto) with_contact_law_and_shear(const KernelSetup& setup, F&& f) {
  auto with_shear = [&]<bool Sheared>() -> decltype(auto) {
    return with_contact_law(setup, [&]<ContactModel Model, ContactEvents Events>() -> decltype(auto) {
      return f.template operator()<Model, Events, Sheared>();
    });
  };
  return setup.box.shear_rate != 0.0 ? with_shear.template operator()<true>() : with_shear.template operator()<false>();
}

}  // namespace shearbench
