#pragma once
// The contact-law coefficients of a run, for both models, computed once when a
// kernel is made (the series law's decay exp(-dt/T_r) and gain, the parallel
// law's R/dt) rather than at every step: a step only adds the Lees-Edwards
// offset to what it hands its pair loop. Units: physics/units.hpp.

#include <shearbench/kernels/kernel.hpp>

namespace shearbench::common {

struct ContactCoefficients {
  ContactUpdate<ContactModel::series> series;
  ContactUpdate<ContactModel::parallel> parallel;

  explicit ContactCoefficients(const KernelSetup& setup)
      : series(setup.law, setup.dt, setup.scheme.update), parallel(setup.law, setup.dt) {}

  template <ContactModel Model>
  [[nodiscard]] const ContactUpdate<Model>& of() const noexcept {
    if constexpr (Model == ContactModel::series) {
      return series;
    } else {
      return parallel;
    }
  }
};

}  // namespace shearbench::common
