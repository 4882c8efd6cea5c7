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

}  // namespace shearbench
