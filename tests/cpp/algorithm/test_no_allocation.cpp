// The algorithms must not allocate. Every heap allocation of the process
// (operator new, Eigen's aligned_malloc, std::vector) ends in malloc, which
// this test executable interposes to count calls while `counting` is set.
// (Not built under AddressSanitizer, which owns malloc itself.)
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>

#include "test_models.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

extern "C" void* malloc(std::size_t n) {
  if (counting) ++allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t s) {
  if (counting) ++allocations;
  return __libc_calloc(n, s);
}
extern "C" void* realloc(void* p, std::size_t n) {
  if (counting) ++allocations;
  return __libc_realloc(p, n);
}

template <typename F>
long allocations_in(F&& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations;
}

TEST_CASE("algorithms do not allocate", "[alloc]") {
  for (bool floating : {false, true}) {
    const flexdyn::Model model = flexdyn_test::random_tree(12, 3, floating);
    flexdyn::Data data(model);
    std::mt19937 rng(4);
    const Eigen::VectorXd q = flexdyn::random_configuration(model, rng);
    const Eigen::VectorXd v = flexdyn_test::random_vector(model.nv, rng);
    const Eigen::VectorXd a = flexdyn_test::random_vector(model.nv, rng);
    flexdyn::AlignedVector<flexdyn::Vector6<double>> fext(model.njoints, flexdyn::Vector6<double>::Ones());
    Eigen::MatrixXd J(6, model.nv);
    CHECK(allocations_in([&] { flexdyn::rnea(model, data, q, v, a); }) == 0);
    CHECK(allocations_in([&] { flexdyn::rnea(model, data, q, v, a, fext); }) == 0);
    CHECK(allocations_in([&] { flexdyn::nonlinear_effects(model, data, q, v); }) == 0);
    CHECK(allocations_in([&] { flexdyn::generalized_gravity(model, data, q); }) == 0);
    CHECK(allocations_in([&] { flexdyn::aba(model, data, q, v, a); }) == 0);
    CHECK(allocations_in([&] { flexdyn::crba(model, data, q); }) == 0);
    CHECK(allocations_in([&] { flexdyn::forward_kinematics(model, data, q, v, a); }) == 0);
    CHECK(allocations_in([&] { flexdyn::update_frame_placements(model, data); }) == 0);
    CHECK(allocations_in([&] { flexdyn::compute_joint_jacobians(model, data, q); }) == 0);
    CHECK(allocations_in([&] {
            flexdyn::frame_jacobian(model, data, model.nframes() - 1, flexdyn::ReferenceFrame::Local, J);
          }) == 0);
    // the counter does see allocations, Eigen's included
    CHECK(allocations_in([&] { flexdyn::Data other(model); }) > 0);
    CHECK(allocations_in([&] { Eigen::VectorXd x(model.nv); x.setZero(); }) > 0);
  }
}

TEST_CASE("compliant dynamics do not allocate", "[alloc]") {
  const flexdyn::CompliantModel cm = flexdyn::load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  flexdyn::CompliantData cd(cm);
  const Eigen::VectorXd q = cm.undeformed_configuration(Eigen::VectorXd::Constant(6, 0.3));
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(cm.nv(), 0.1), u = Eigen::VectorXd::Constant(6, 0.2);
  CHECK(allocations_in([&] { flexdyn::compliant_forward_dynamics(cm, cd, q, v, u); }) == 0);
  const flexdyn::SmallDeformationModel sm(cm);
  flexdyn::SmallDeformationData sd(sm);
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(sm.nx(), 1e-3), xd = Eigen::VectorXd::Constant(sm.nx(), 0.1);
  CHECK(allocations_in([&] { flexdyn::small_deformation_forward_dynamics<double>(sm, sd, x, xd, u); }) == 0);
  CHECK(allocations_in([&] { flexdyn::small_deformation_inverse_dynamics<double>(sm, sd, x, xd, u); }) == 0);
}
