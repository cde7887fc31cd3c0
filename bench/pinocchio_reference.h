/* Plain-C interface of the Pinocchio reference library used by the timing bench.
 *
 * The library (bench/pinocchio_reference.cpp) is compiled against the Pinocchio wheel's own Eigen,
 * Boost and urdfdom, with hidden visibility; only fdpin_get_api() is exported. Nothing Eigen- or
 * Pinocchio-typed crosses this boundary: a model is an opaque handle, vectors are plain double
 * arrays, matrices are column-major double arrays. The timing binary dlopen()s the library and
 * calls fdpin_get_api() (see bench/CMakeLists.txt for why it is not linked).
 *
 * Layouts follow Pinocchio (and flexdyn): q has nq entries, v / a / tau / ddq have nv entries.
 */
#ifndef FLEXDYN_BENCH_PINOCCHIO_REFERENCE_H
#define FLEXDYN_BENCH_PINOCCHIO_REFERENCE_H

#if defined(FDPIN_BUILDING)
#define FDPIN_EXPORT __attribute__((visibility("default")))
#else
#define FDPIN_EXPORT
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define FDPIN_API_VERSION 2

/** A Pinocchio Model together with one Data. */
typedef struct fdpin_model fdpin_model;

/** Pinocchio algorithm conventions (pinocchio::Convention). */
enum { FDPIN_LOCAL = 0, FDPIN_WORLD = 1 };

typedef struct fdpin_api {
  int api_version; /**< FDPIN_API_VERSION of the library */
  /** Pinocchio version, Eigen version, compiler and flags the library was built with. */
  const char* (*build_info)(void);

  /** Load a URDF file / URDF text (pinocchio::urdf::buildModel / buildModelFromXML). A free-flyer
   *  "root_joint" is added when floating_base != 0. NULL on failure, the message copied to err. */
  fdpin_model* (*load_urdf_file)(const char* path, int floating_base, char* err, int errlen);
  fdpin_model* (*load_urdf_xml)(const char* xml, int floating_base, char* err, int errlen);
  void (*destroy)(fdpin_model* m);

  int (*nq)(const fdpin_model* m);
  int (*nv)(const fdpin_model* m);
  int (*njoints)(const fdpin_model* m); /**< including the universe */
  const char* (*joint_name)(const fdpin_model* m, int joint);
  int (*joint_idx_q)(const fdpin_model* m, int joint);
  int (*joint_idx_v)(const fdpin_model* m, int joint);

  /* One call each, results copied out. Return 0 on success, -1 on error (message to stderr). */
  int (*rnea)(fdpin_model* m, const double* q, const double* v, const double* a, double* tau);
  int (*aba)(fdpin_model* m, int convention, const double* q, const double* v, const double* tau,
             double* ddq);
  /** M (nv x nv, column-major) exactly as Pinocchio leaves data.M: the strict lower triangle is
   *  not computed (zero / stale), read the upper triangle only. */
  int (*crba)(fdpin_model* m, int convention, const double* q, double* M);
  /** Joint placements oMi after forwardKinematics(q): njoints x 12 doubles, per joint R (3x3,
   *  column-major) then p (3). */
  int (*forward_kinematics)(fdpin_model* m, const double* q, double* oMi);
  /** data.J after computeJointJacobians(q): 6 x nv, column-major (world frame). */
  int (*joint_jacobians)(fdpin_model* m, const double* q, double* J);

  /* Timing batches: `passes` passes over K states stored back to back (q_k = Q + k nq,
   * v_k = V + k nv, ...), i.e. passes * K calls. Return a checksum of one output entry per call
   * (so that no call can be optimized away); nothing is copied out. */
  double (*batch_rnea)(fdpin_model* m, int K, int passes, const double* Q, const double* V,
                       const double* A);
  double (*batch_aba)(fdpin_model* m, int convention, int K, int passes, const double* Q,
                      const double* V, const double* TAU);
  double (*batch_crba)(fdpin_model* m, int convention, int K, int passes, const double* Q);
  double (*batch_forward_kinematics)(fdpin_model* m, int K, int passes, const double* Q);
  double (*batch_joint_jacobians)(fdpin_model* m, int K, int passes, const double* Q);

  /* Rigid contacts (version 2): 6-D contacts (RigidConstraintModel CONTACT_6D, LOCAL) welding the
   * named frames, for constraintDynamics with its exact solve (ProximalSettings mu = 0). Return 0
   * on success, -1 on error (message to err). */
  int (*set_flat_contacts)(fdpin_model* m, int n, const char* const* frames, char* err, int errlen);
  /** ddq (nv) and the contact forces lambda (6 n) of constraintDynamics. */
  int (*constraint_dynamics)(fdpin_model* m, const double* q, const double* v, const double* tau, double* ddq,
                             double* lambda);
  double (*batch_constraint_dynamics)(fdpin_model* m, int K, int passes, const double* Q, const double* V,
                                      const double* TAU);
} fdpin_api;

/** The function table; the only exported symbol of the library. */
FDPIN_EXPORT const fdpin_api* fdpin_get_api(void);
typedef const fdpin_api* (*fdpin_get_api_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* FLEXDYN_BENCH_PINOCCHIO_REFERENCE_H */
