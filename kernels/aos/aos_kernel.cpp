#include "aos/aos_kernel.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <shearbench/physics/list_staleness.hpp>
#include <shearbench/physics/pair_geometry.hpp>

namespace shearbench {
namespace {

// Contacts of the previous list (or of a loaded state) indexed by the lower
// particle id, for the history look-up of a rebuild: O(N + contacts) to build,
// a scan of a few entries per look-up.
class HistoryIndex {
 public:
  HistoryIndex(std::size_t particles, const std::vector<ContactRecord>& contacts)
      : start_(particles + 1, 0), partner_(contacts.size()) {
    for (const ContactRecord& c : contacts) ++start_[c.i + 1];
    for (std::size_t p = 0; p < particles; ++p) start_[p + 1] += start_[p];
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (const ContactRecord& c : contacts) partner_[fill[c.i]++] = {c.j, c.force};
  }

  // The force of pair (lower, upper) if it was in contact.
  [[nodiscard]] const double* find(std::uint32_t lower, std::uint32_t upper) const noexcept {
    for (std::uint32_t k = start_[lower]; k < start_[lower + 1]; ++k) {
      if (partner_[k].first == upper) return &partner_[k].second;
    }
    return nullptr;
  }

 private:
  std::vector<std::uint32_t> start_;
  std::vector<std::pair<std::uint32_t, double>> partner_;
};

void check_setup(const KernelSetup& setup) {
  if (setup.threads < 1 || setup.threads > AosKernel::max_threads) {
    throw std::invalid_argument("threads = " + std::to_string(setup.threads) +
                                " is out of range for kernel 'aos': it must be between 1 and " +
                                std::to_string(AosKernel::max_threads));
  }
  if (!(setup.skin >= 0.0)) {
    throw std::invalid_argument("skin = " + std::to_string(setup.skin) + " is out of range: it must be >= 0");
  }
}

void reset_sample(StepSample& s, std::size_t bins) {
  s.contact_virial.setZero();
  s.kinetic.setZero();
  s.profile_velocity_sum.assign(bins, 0.0);
  s.profile_count.assign(bins, 0.0);
  s.contacts = 0;
}

}  // namespace

AosKernel::AosKernel(const KernelSetup& setup, AosOptions options)
    : setup_((check_setup(setup), setup)),
      options_(options),
      cells_(setup.box, setup.law.contact_distance + setup.skin) {
  const auto t = static_cast<std::size_t>(setup_.threads);
  deferred_.resize(t * t);
}

std::size_t AosKernel::range_begin(int thread) const noexcept {
  // Whole blocks per thread so that every sampling block has one owner.
  const std::size_t blocks = (particles_.size() + kBlock - 1) / kBlock;
  const std::size_t first_block = blocks * static_cast<std::size_t>(thread) / static_cast<std::size_t>(setup_.threads);
  return std::min(first_block * kBlock, particles_.size());
}

void AosKernel::load(const SystemState& state) {
  const std::size_t n = state.size();
  if (state.velocity.size() != n) throw std::invalid_argument("state has mismatched position and velocity arrays");
  if (n >= std::size_t{0xffffffff}) throw std::invalid_argument("state has too many particles for 32-bit ids");
  for (const ContactRecord& c : state.contacts) {
    if (c.i >= c.j || c.j >= n) throw std::invalid_argument("state has a contact with invalid particle ids");
  }
  step_ = state.step;
  particles_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    particles_[k] = {state.position[k], state.velocity[k], state.position[k].z(), static_cast<std::uint32_t>(k)};
  }
  force_.assign(n, Vec3::Zero());
  nonaffine_displacement_.assign(n, Vec3::Zero());
  block_samples_.resize((n + kBlock - 1) / kBlock);
  const double offset = setup_.box.offset(step_, setup_.dt);
  rebuild(offset, state.contacts);

  // The net force at the loaded time, summed over the given contacts in their
  // order, as the oracle does.
  std::vector<std::uint32_t> storage_of(n);
  for (std::size_t k = 0; k < n; ++k) storage_of[particles_[k].id] = static_cast<std::uint32_t>(k);
  for (const ContactRecord& c : state.contacts) {
    const std::uint32_t i = storage_of[c.i], j = storage_of[c.j];
    const Separation sep = minimum_image(setup_.box, offset, particles_[j].position - particles_[i].position);
    const Vec3 normal = sep.vector.normalized();
    force_[i] -= c.force * normal;
    force_[j] += c.force * normal;
  }
}

std::vector<ContactRecord> AosKernel::current_contacts() const {
  std::vector<ContactRecord> contacts;
  const std::size_t n = particles_.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      const Neighbour& e = neighbours_[p];
      if (!e.in_contact) continue;
      const std::uint32_t a = particles_[i].id, b = particles_[e.partner].id;
      contacts.push_back({std::min(a, b), std::max(a, b), e.force});
    }
  }
  std::sort(contacts.begin(), contacts.end());
  return contacts;
}

void AosKernel::save(SystemState& state) const {
  const std::size_t n = particles_.size();
  state.step = step_;
  state.position.resize(n);
  state.velocity.resize(n);
  for (const Particle& p : particles_) {
    state.position[p.id] = p.position;
    state.velocity[p.id] = p.velocity;
  }
  state.contacts = current_contacts();
}

void AosKernel::rebuild(double offset, const std::vector<ContactRecord>& history) {
  const std::size_t n = particles_.size();
  const HistoryIndex old_contacts(n, history);
  const std::uint32_t cell_count = cells_.cell_count();

  cell_of_.resize(n);
  for (std::size_t k = 0; k < n; ++k) cell_of_[k] = cells_.cell_of(particles_[k].position);
  cell_start_.assign(cell_count + 1, 0);
  for (std::uint32_t c : cell_of_) ++cell_start_[c + 1];
  for (std::uint32_t c = 0; c < cell_count; ++c) cell_start_[c + 1] += cell_start_[c];
  // Counting sort by cell; stable, so members of a cell stay in storage order.
  cell_members_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) cell_members_[fill[cell_of_[k]]++] = static_cast<std::uint32_t>(k);
  }
  if (options_.sort_at_rebuild) {
    // Storage order becomes cell order: members of a cell are contiguous.
    std::vector<Particle> sorted(n);
    for (std::size_t k = 0; k < n; ++k) sorted[k] = particles_[cell_members_[k]];
    particles_.swap(sorted);
    for (std::uint32_t c = 0; c < cell_count; ++c) {
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        cell_of_[k] = c;
        cell_members_[k] = k;
      }
    }
  }

  row_start_.assign(n + 1, 0);
  neighbours_.clear();
  neighbours_.reserve(n * 5);
  const double cutoff = setup_.law.contact_distance + setup_.skin;
  const double cutoff_squared = cutoff * cutoff;
  std::vector<std::uint32_t> candidates;
  std::vector<std::uint32_t> row;
  std::uint32_t candidates_of = cell_count;  // none yet
  for (std::size_t i = 0; i < n; ++i) {
    if (cell_of_[i] != candidates_of) {
      candidates_of = cell_of_[i];
      cells_.candidate_cells(candidates_of, offset, candidates);
    }
    const Vec3& xi = particles_[i].position;
    row.clear();
    for (std::uint32_t c : candidates) {
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const std::uint32_t j = cell_members_[k];
        if (j <= i) continue;
        const Separation sep = minimum_image(setup_.box, offset, particles_[j].position - xi);
        if (sep.vector.squaredNorm() < cutoff_squared) row.push_back(j);
      }
    }
    std::sort(row.begin(), row.end());
    const std::uint32_t id_i = particles_[i].id;
    for (std::uint32_t j : row) {
      const std::uint32_t id_j = particles_[j].id;
      const double* force = old_contacts.find(std::min(id_i, id_j), std::max(id_i, id_j));
      neighbours_.push_back({j, force ? 1u : 0u, force ? *force : 0.0});
    }
    row_start_[i + 1] = static_cast<std::uint32_t>(neighbours_.size());
  }

  for (std::size_t k = 0; k < n; ++k) {
    nonaffine_displacement_[k].setZero();
    particles_[k].build_height = particles_[k].position.z();
  }
  build_step_ = step_;
  ++counters_.rebuilds;
}

bool AosKernel::list_may_be_stale(double max_displacement_squared) const {
  if (setup_.skin <= 0.0) return true;
  // sqrt is monotonic and correctly rounded: this is the largest |D| exactly.
  const double max_displacement = std::sqrt(max_displacement_squared);
  const double elapsed = static_cast<double>(step_ - build_step_) * setup_.dt;
  return neighbour_list_may_be_stale(max_displacement, elapsed, setup_.box.shear_rate, setup_.law.contact_distance,
                                     setup_.skin);
}

double AosKernel::kick_drift_wrap(std::size_t first, std::size_t last, double offset) {
  const double dt = setup_.dt;
  const double kick = dt * (1.0 / setup_.mass);
  const double shear_rate = setup_.box.shear_rate;
  const double side = setup_.box.side;
  double max_squared = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    Particle& p = particles_[i];
    p.velocity += kick * force_[i];
    p.position += dt * p.velocity;
    Vec3 affine_velocity = Vec3::Zero();
    affine_velocity.x() = shear_rate * p.build_height;
    Vec3& displacement = nonaffine_displacement_[i];
    displacement += dt * (p.velocity - affine_velocity);
    const int crossings = wrap_into_box(setup_.box, offset, p.position, p.velocity);
    // The velocity jumped by the image velocity; move the affine reference with it.
    p.build_height -= crossings * side;
    max_squared = std::max(max_squared, displacement.squaredNorm());
  }
  return max_squared;
}

template <ContactModel Model, bool Sample>
std::uint64_t AosKernel::evaluate_range(int thread, double offset) {
  const ContactUpdate<Model> update(setup_.law, setup_.dt);
  const LeesEdwardsBox box = setup_.box;
  const double dt = setup_.dt;
  const double r0 = setup_.law.contact_distance;
  // Pairs with r^2 at or above this cannot have r < r0 after rounding of the sqrt.
  const double r0_squared_bound = r0 * r0 * (1.0 + 1e-12);
  const std::size_t first = range_begin(thread), last = range_end(thread);
  const auto threads = static_cast<std::size_t>(setup_.threads);
  for (std::size_t owner = static_cast<std::size_t>(thread) + 1; owner < threads; ++owner) {
    deferred_[static_cast<std::size_t>(thread) * threads + owner].clear();
  }
  std::uint64_t contacts = 0;
  const Particle* const particles = particles_.data();
  Vec3* const force = force_.data();
  Neighbour* const neighbours = neighbours_.data();
  for (std::size_t block_end = last; block_end > first;) {
    const std::size_t block_begin = (block_end - 1) / kBlock * kBlock;
    for (std::size_t i = block_end; i-- > block_begin;) {
      const Particle& pi = particles[i];
      Vec3 fi = Vec3::Zero();
      for (std::uint32_t p = row_start_[i], end = row_start_[i + 1]; p < end; ++p) {
        Neighbour& e = neighbours[p];
        const std::uint32_t j = e.partner;
        const Particle& pj = particles[j];
        const Separation sep = minimum_image(box, offset, pj.position - pi.position);
        const double r_squared = sep.vector.squaredNorm();
        if (r_squared >= r0_squared_bound) {
          e.in_contact = 0;
          continue;
        }
        const double r = std::sqrt(r_squared);
        if (r >= r0) {
          e.in_contact = 0;
          continue;
        }
        const Vec3 dv = image_relative_velocity(box, pi.velocity, pj.velocity, sep.image_z);
        const double approach = approach_increment(sep.vector, r, dv, dt);
        const bool new_contact = e.in_contact == 0;
        const double f = update(new_contact ? 0.0 : e.force, approach, r0 - r, new_contact);
        e.force = f;
        e.in_contact = 1;
        ++contacts;
        const Vec3 pair_force = (f / r) * sep.vector;  // on j; -pair_force on i
        fi -= pair_force;
        if (j < last) {
          force[j] += pair_force;
        } else {
          // Partner owned by a higher thread: deferred (only when threads > 1).
          std::size_t owner = static_cast<std::size_t>(thread) + 1;
          while (j >= range_end(static_cast<int>(owner))) ++owner;
          deferred_[static_cast<std::size_t>(thread) * threads + owner].push_back({j, pair_force});
        }
        if constexpr (Sample) add_contact_sample(block_samples_[block_begin / kBlock], sep.vector, r, f);
      }
      force[i] = fi;
    }
    block_end = block_begin;
  }
  return contacts;
}

void AosKernel::apply_deferred(int thread) {
  const auto threads = static_cast<std::size_t>(setup_.threads);
  const auto owner = static_cast<std::size_t>(thread);
  // The nearest lower range holds the higher rows: its contributions come first.
  for (std::size_t source = owner; source-- > 0;) {
    for (const DeferredForce& d : deferred_[source * threads + owner]) force_[d.particle] += d.force;
  }
}

void AosKernel::sample_particles(int thread) {
  const double half_kick = 0.5 * setup_.dt * (1.0 / setup_.mass);
  const std::size_t first = range_begin(thread), last = range_end(thread);
  for (std::size_t i = first; i < last; ++i) {
    const Particle& p = particles_[i];
    const Vec3 v_now = p.velocity + half_kick * force_[i];
    add_particle_sample(block_samples_[i / kBlock], setup_.box, setup_.mass, p.position, v_now);
  }
}

template <ContactModel Model, bool Sample>
StepSample AosKernel::step_with() {
  const std::size_t n = particles_.size();
  const double offset = setup_.box.offset(step_ + 1, setup_.dt);
  if constexpr (Sample) {
    for (StepSample& s : block_samples_) reset_sample(s, setup_.profile_bins);
  }
  auto advance = [&](double max_displacement_squared) {
    ++step_;
    ++counters_.steps;
    if (list_may_be_stale(max_displacement_squared)) rebuild(offset, {});
  };

  std::uint64_t contacts = 0;
  if (setup_.threads == 1) {
    advance(kick_drift_wrap(0, n, offset));
    contacts = evaluate_range<Model, Sample>(0, offset);
    if constexpr (Sample) sample_particles(0);
  } else {
#pragma omp parallel num_threads(setup_.threads)
    {
      const int thread = omp_get_thread_num();
      thread_max_displacement_[thread] = kick_drift_wrap(range_begin(thread), range_end(thread), offset);
#pragma omp barrier
#pragma omp single
      {
        double max_squared = 0.0;
        for (int t = 0; t < setup_.threads; ++t) max_squared = std::max(max_squared, thread_max_displacement_[t]);
        advance(max_squared);
      }  // implicit barrier: the list is current for everyone
      thread_contacts_[thread] = evaluate_range<Model, Sample>(thread, offset);
#pragma omp barrier
      apply_deferred(thread);
      // A thread's own particles are final once its deferred forces are in.
      if constexpr (Sample) sample_particles(thread);
    }
    for (int t = 0; t < setup_.threads; ++t) contacts += thread_contacts_[t];
  }
  counters_.contact_updates += contacts;

  StepSample result;
  result.contacts = contacts;
  if constexpr (Sample) {
    reset_sample(result, setup_.profile_bins);
    result.contacts = contacts;
    // Block order, whatever the thread count.
    for (const StepSample& s : block_samples_) {
      result.contact_virial += s.contact_virial;
      result.kinetic += s.kinetic;
      for (std::size_t b = 0; b < setup_.profile_bins; ++b) {
        result.profile_velocity_sum[b] += s.profile_velocity_sum[b];
        result.profile_count[b] += s.profile_count[b];
      }
    }
  }
  return result;
}

StepSample AosKernel::step(bool sample) {
  if (setup_.model == ContactModel::series) {
    return sample ? step_with<ContactModel::series, true>() : step_with<ContactModel::series, false>();
  }
  return sample ? step_with<ContactModel::parallel, true>() : step_with<ContactModel::parallel, false>();
}

}  // namespace shearbench
