#pragma once
// The compile-time features of one step, so that a kernel instantiated for one
// contact model, one contact-event treatment, without shear or without sampling
// contains none of the other work (template policies, as in LAMMPS's
// eval<EVFLAG, ...>): the run-time choice is made once per step by
// with_step_features, never inside the pair loop.

#include <shearbench/kernels/kernel.hpp>

namespace shearbench {

template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sampled>
struct StepFeatures {
  static constexpr ContactModel model = Model;
  static constexpr ContactEvents events = Events;  // always touch for the parallel model
  static constexpr bool sheared = Sheared;         // Lees-Edwards images (else plain periodic)
  static constexpr bool sampled = Sampled;         // accumulate the contact virial and kinetic tensor
};

namespace detail {

template <ContactModel Model, ContactEvents Events, class F>
decltype(auto) with_shear_and_sampling(const KernelSetup& setup, bool sample, F& f) {
  auto by_sampling = [&]<bool Sheared>() -> decltype(auto) {
    return sample ? f.template operator()<StepFeatures<Model, Events, Sheared, true>>()
                  : f.template operator()<StepFeatures<Model, Events, Sheared, false>>();
  };
  return setup.box.shear_rate != 0.0 ? by_sampling.template operator()<true>()
                                     : by_sampling.template operator()<false>();
}

// Events a kernel does not implement (Supported, a contact_events_of bit set)
// are never instantiated: the registry refuses them before a kernel is made.
template <unsigned Supported, ContactEvents Events>
inline constexpr ContactEvents kSupportedOrTouch = ((Supported >> static_cast<unsigned>(Events)) & 1u) != 0
                                                       ? Events
                                                       : ContactEvents::touch;

}  // namespace detail

// Calls f.template operator()<StepFeatures<...>>() for setup's model, contact
// events and shear (sheared = shear_rate != 0, so that an unsheared box runs a
// pair loop without Lees-Edwards images) and for `sample`. The parallel law has
// no events to choose: check_contact_scheme admits only the plain scheme for it.
template <unsigned Supported = kAllContactEvents, class F>
decltype(auto) with_step_features(const KernelSetup& setup, bool sample, F&& f) {
  if (setup.model == ContactModel::parallel) {
    return detail::with_shear_and_sampling<ContactModel::parallel, ContactEvents::touch>(setup, sample, f);
  }
  switch (setup.scheme.events) {
    case ContactEvents::step: {
      constexpr ContactEvents kEvents = detail::kSupportedOrTouch<Supported, ContactEvents::step>;
      return detail::with_shear_and_sampling<ContactModel::series, kEvents>(setup, sample, f);
    }
    case ContactEvents::corrected: {
      constexpr ContactEvents kEvents = detail::kSupportedOrTouch<Supported, ContactEvents::corrected>;
      return detail::with_shear_and_sampling<ContactModel::series, kEvents>(setup, sample, f);
    }
    case ContactEvents::touch:
      break;
  }
  return detail::with_shear_and_sampling<ContactModel::series, ContactEvents::touch>(setup, sample, f);
}

}  // namespace shearbench
