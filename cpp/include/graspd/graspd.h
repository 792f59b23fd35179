/*
 * graspd C ABI: differentiable contact-rich grasp synthesis (Grasp'D).
 *
 * Rules that hold for every function below:
 *  - Every function returns a graspd_status; GRASPD_OK (0) is success. On failure
 *    graspd_last_error() returns a message for the calling thread (valid until the
 *    next graspd call on that thread). Outputs are left untouched on failure unless
 *    stated otherwise. No C++ exception crosses this boundary, nothing aborts.
 *  - Handles are opaque. A graspd_hand and a graspd_sdf are immutable after
 *    creation and may be shared by any number of threads. *_destroy(NULL) is a no-op.
 *  - Arrays are row-major double (unless stated), sized by explicit counts. Shapes
 *    and units are given as "points (n x 3) [m]". Poses are in the object frame.
 *  - A base pose is 7 doubles: position (x, y, z) [m] then quaternion (x, y, z, w).
 *    The quaternion need not be unit: it is normalised inside, and its adjoint is
 *    the gradient with respect to the unnormalised value (see docs/kinematics.md).
 *  - Adjoint functions follow Warp's order: primal inputs, then one adj_ output per
 *    differentiable input (accumulated with +=, so zero them first), then the incoming
 *    adjoints of the outputs. Naming: the C ABI names an adjoint graspd_<object>_<verb>_adj
 *    (C naming, the object first, then the verb, then _adj: graspd_sdf_query_adj is the
 *    adjoint of graspd_sdf_query, so a function and its adjoint sort side by side), while the
 *    C++ internals name it adj_<forward> after Warp (graspd::adj_contact_force is the adjoint
 *    of graspd::contact_force). The arrays they take are adj_<array> in both.
 *  - Outputs carry their capacity (zstd style): an output whose size depends on the hand
 *    (num_dofs, num_links, num_points) or on the model is followed by `<name>_capacity`, the
 *    number of ELEMENTS (doubles or int32s, numpy's .size; not bytes, not rows) the buffer
 *    holds. A capacity below the size needed fails with GRASPD_ERR_INVALID_ARGUMENT, nothing
 *    written, and a message naming the output, its capacity and the size needed. Outputs
 *    shaped like an input of the same call (adj_base like base, adj_q like q, energy and L
 *    (B)) carry none: they are sized as that input is. Two-call queries (mesh arrays, link
 *    shapes, disturbance sets) pass a count in and out instead, in ROWS
 *    (vertices, faces, shapes, velocity sets), as documented there.
 *  - Threads: calls that loop over points or configurations use OpenMP with the calling
 *    thread's default count (graspd_set_num_threads). That default is per calling thread:
 *    a thread that never set it, a new one included, uses the OpenMP default (all cores, or
 *    OMP_NUM_THREADS); graspd_synthesize takes its own (graspd_synth_options.threads).
 */
#ifndef GRASPD_GRASPD_H
#define GRASPD_GRASPD_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#if defined(GRASPD_BUILDING_LIBRARY)
#define GRASPD_API __declspec(dllexport)
#else
#define GRASPD_API __declspec(dllimport)
#endif
#else
#define GRASPD_API __attribute__((visibility("default")))
#endif

#define GRASPD_VERSION_MAJOR 0
#define GRASPD_VERSION_MINOR 8
#define GRASPD_VERSION_PATCH 0
/* MAJOR * 10000 + MINOR * 100 + PATCH */
#define GRASPD_VERSION_NUMBER \
  (GRASPD_VERSION_MAJOR * 10000 + GRASPD_VERSION_MINOR * 100 + GRASPD_VERSION_PATCH)

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes. Values are pinned and never renumbered. */
typedef enum graspd_status {
  GRASPD_OK = 0,
  GRASPD_ERR_INVALID_ARGUMENT = 1, /* null pointer, wrong size, out-of-range option */
  GRASPD_ERR_IO = 2,               /* file missing, unreadable, unwritable */
  GRASPD_ERR_PARSE = 3,            /* malformed URDF / XML / grid file */
  GRASPD_ERR_INVALID_MODEL = 4,    /* URDF structure: missing link, cycle, unknown base_link */
  GRASPD_ERR_INVALID_MESH = 5,     /* empty, degenerate or volume-less mesh */
  GRASPD_ERR_NON_FINITE = 6,       /* NaN or inf in an input */
  GRASPD_ERR_OUT_OF_MEMORY = 7,
  GRASPD_ERR_INTERNAL = 8,
  GRASPD_ERR_CANCELLED = 9         /* a progress callback asked to stop */
} graspd_status;

/* Message of the last failure on this thread ("" if none). Never NULL. */
GRASPD_API const char* graspd_last_error(void);
/* Runtime version as GRASPD_VERSION_NUMBER; compare with the header's. */
GRASPD_API int graspd_version(void);
GRASPD_API const char* graspd_version_string(void);
/* Default number of OpenMP threads of the calls made from the calling thread (0 = OpenMP
 * default), kept per calling thread (thread-local): setting it on one thread never changes
 * another's, and a thread that has not set it (every new thread) starts from the OpenMP
 * default. graspd_synthesize takes its own count (graspd_synth_options.threads; 0 there
 * means this default). n < 0 fails with INVALID_ARGUMENT. graspd_get_num_threads returns
 * the count the calling thread's calls use (>= 1: the OpenMP default when unset or 0). */
GRASPD_API graspd_status graspd_set_num_threads(int n);
GRASPD_API int graspd_get_num_threads(void);

/* ======================================================================== */
/* Object signed distance grids                                              */
/* ======================================================================== */
typedef struct graspd_sdf graspd_sdf;

typedef struct graspd_sdf_info {
  int64_t dims[3];        /* nodes along x, y, z */
  double origin[3];       /* position of node (0,0,0) [m] */
  double spacing;         /* node spacing h [m] (cubic cells) */
  double bbox_min[3];     /* bounding box of the source mesh [m] */
  double bbox_max[3];
  int64_t num_vertices;   /* of the source mesh the grid was built from */
  int64_t num_faces;
  double unreliable_line_fraction; /* share of sign rays that crossed the surface an odd
                                      number of times (holes); 0 for watertight meshes */
  double min_value;       /* smallest grid value [m] (negative inside) */
  double max_value;
} graspd_sdf_info;

/*
 * Build a grid from a triangle mesh: vertices (nv x 3) [m], faces (nf x 3) int32
 * vertex indices. The grid spans the mesh bounding box padded by `padding` [m],
 * with `resolution` cells along the longest axis (cubic cells). Distances are exact
 * within 2 cells of the surface and over-estimate by at most sqrt(3) cells beyond;
 * signs come from ray-parity votes along the three axes (docs/sdf.md).
 */
GRASPD_API graspd_status graspd_sdf_create_from_arrays(const double* vertices, int64_t nv,
                                                       const int32_t* faces, int64_t nf,
                                                       int64_t resolution, double padding,
                                                       graspd_sdf** out);
/* Same, from a mesh file read with assimp (OBJ, STL, PLY, DAE, ...), vertices times `scale`. */
GRASPD_API graspd_status graspd_sdf_create_from_file(const char* path, double scale,
                                                     int64_t resolution, double padding,
                                                     graspd_sdf** out);
GRASPD_API graspd_status graspd_sdf_load(const char* path, graspd_sdf** out); /* damaged: PARSE, docs/sdf.md */
GRASPD_API graspd_status graspd_sdf_save(const graspd_sdf* sdf, const char* path);
GRASPD_API void graspd_sdf_destroy(graspd_sdf* sdf);
GRASPD_API graspd_status graspd_sdf_get_info(const graspd_sdf* sdf, graspd_sdf_info* out);
/* The mesh the grid was built from (after scaling): vertices (nv x 3) [m], faces (nf x 3)
 * int32. Two calls: first vertices = faces = NULL, and *nv, *nf (out) get the counts; then
 * with the buffers, *nv and *nf are in and out: in, each buffer's capacity in ROWS (vertices
 * holds *nv x 3 doubles, faces *nf x 3 int32s); out, the counts. A capacity below its count
 * fails with INVALID_ARGUMENT, nothing written (*nv, *nf included). Either buffer may be
 * NULL alone. A grid read with graspd_sdf_load has the mesh its file holds (docs/sdf.md). */
GRASPD_API graspd_status graspd_sdf_get_mesh(const graspd_sdf* sdf, double* vertices, int64_t* nv,
                                             int32_t* faces, int64_t* nf);
/* Copy grid values (dims[2] x dims[1] x dims[0], x fastest) [m] into out. */
GRASPD_API graspd_status graspd_sdf_get_values(const graspd_sdf* sdf, float* out, int64_t count);

/*
 * phi(x) - r and its gradient at points (n x 3) [m]: trilinear interpolation inside
 * the grid; outside, phi(clamp(x)) + |x - clamp(x)| (paper sec. 3.2). r [m] is the
 * coarse-to-fine level-set offset (the surface is phi = r). phi (n) [m]; grad (n x 3)
 * may be NULL.
 */
GRASPD_API graspd_status graspd_sdf_query(const graspd_sdf* sdf, const double* points,
                                          int64_t n, double r, double* phi, double* grad);
/* Adjoint: adj_points: (n x 3) += dL/dpoints given adj_phi: (n) and adj_grad: (n x 3, or NULL). */
GRASPD_API graspd_status graspd_sdf_query_adj(const graspd_sdf* sdf, const double* points,
                                              int64_t n, double r, double* adj_points,
                                              const double* adj_phi, const double* adj_grad);

/* ======================================================================== */
/* Hands from URDF                                                           */
/* ======================================================================== */
typedef struct graspd_hand graspd_hand;

typedef enum graspd_geometry { GRASPD_GEOMETRY_COLLISION = 0, GRASPD_GEOMETRY_VISUAL = 1 } graspd_geometry;
typedef enum graspd_joint_type {
  GRASPD_JOINT_FIXED = 0,
  GRASPD_JOINT_REVOLUTE = 1,
  GRASPD_JOINT_CONTINUOUS = 2,
  GRASPD_JOINT_PRISMATIC = 3
} graspd_joint_type;

typedef struct graspd_hand_options {
  const char* base_link;     /* root of the hand subtree; NULL or "" = URDF root */
  int geometry;              /* graspd_geometry: link geometry used for points and SDFs; a link
                                without <collision> uses its <visual> elements either way */
  int64_t n_points;          /* surface contact points over all links (>= 0) */
  uint64_t seed;             /* seed of the deterministic point sampling */
  const char* package_dirs;  /* directories for package:// URIs, separated by ':' or ';'
                                (NULL = none; ROS_PACKAGE_PATH is always searched too) */
  int64_t link_sdf_resolution; /* cells on the longest axis of each link grid (0 = 24) */
  /* Self-collision pairs by link name, "a,b;c,d" (pairs separated by ';' or a newline, the
   * two names by ','; spaces around names ignored; NULL or "" = none); docs/kinematics.md.
   * extra: always checked (whatever the pruning rule says); remove: never checked. An
   * unknown link name is GRASPD_ERR_INVALID_ARGUMENT. */
  const char* extra_collision_pairs;
  const char* remove_collision_pairs;
  double self_collision_margin; /* [m] >= 0: self-collision acts within this distance (2e-3) */
} graspd_hand_options;

/* Fill options with defaults: collision geometry, 3000 points, seed 0, no pair edits,
 * a 2 mm self-collision margin. */
GRASPD_API void graspd_hand_options_default(graspd_hand_options* opts);
GRASPD_API graspd_status graspd_hand_create_from_urdf(const char* urdf_path,
                                                      const graspd_hand_options* opts,
                                                      graspd_hand** out);
/* Same from URDF text; relative mesh paths resolve against base_dir (may be NULL). */
GRASPD_API graspd_status graspd_hand_create_from_urdf_string(const char* urdf_xml,
                                                             const char* base_dir,
                                                             const graspd_hand_options* opts,
                                                             graspd_hand** out);
GRASPD_API void graspd_hand_destroy(graspd_hand* hand);

/* Sizes: links (in topological order, root first), movable non-mimic joints (= dofs),
 * all joints (one per non-root link), contact points. */
GRASPD_API graspd_status graspd_hand_get_sizes(const graspd_hand* hand, int64_t* num_links,
                                               int64_t* num_dofs, int64_t* num_joints,
                                               int64_t* num_points);
GRASPD_API const char* graspd_hand_name(const graspd_hand* hand);
/* Name of link i; NULL if out of range. */
GRASPD_API const char* graspd_hand_link_name(const graspd_hand* hand, int64_t i);
/* Parent link index of link i (-1 for the root). */
GRASPD_API graspd_status graspd_hand_link_parent(const graspd_hand* hand, int64_t i, int64_t* out);
/* Name of dof j (movable non-mimic joints in URDF order); NULL if out of range. */
GRASPD_API const char* graspd_hand_dof_name(const graspd_hand* hand, int64_t j);
/* Limits of the dofs: lower, upper (num_dofs) [rad or m], each may be NULL; continuous joints
 * give -inf / +inf. */
GRASPD_API graspd_status graspd_hand_dof_limits(const graspd_hand* hand, double* lower,
                                                int64_t lower_capacity, double* upper,
                                                int64_t upper_capacity);
/* The rest pose q (num_dofs) [rad or m]: the middle of each dof's range, 0 for a dof with an
 * unbounded side (continuous joints); the pose contact points are selected in. q may be NULL
 * only for a hand without dofs. */
GRASPD_API graspd_status graspd_hand_neutral(const graspd_hand* hand, double* q, int64_t q_capacity);

typedef struct graspd_joint_info {
  const char* name;
  int type;                /* graspd_joint_type */
  int64_t child_link;      /* index of the link this joint moves */
  int64_t parent_link;
  int64_t dof;             /* index into q driving it, -1 for fixed */
  double multiplier;       /* joint value = multiplier * q[dof] + offset (mimic; 1, 0 otherwise) */
  double offset;
  int is_mimic;
  double axis[3];          /* unit axis in the joint frame */
  double lower, upper;     /* URDF limits of this joint */
} graspd_joint_info;
/* Joint i, i in [0, num_joints); strings live as long as the hand. */
GRASPD_API graspd_status graspd_hand_joint_info(const graspd_hand* hand, int64_t i,
                                                graspd_joint_info* out);

/* Contact points in their link frames: points (np x 3) [m], normals (np x 3) outward
 * unit, links (np) link index. Any output may be NULL. */
GRASPD_API graspd_status graspd_hand_contact_points(const graspd_hand* hand, double* points,
                                                    int64_t points_capacity, double* normals,
                                                    int64_t normals_capacity, int32_t* links,
                                                    int64_t links_capacity);
/* Link geometry mesh in the link frame (collision or visual as chosen at creation):
 * vertices (nv x 3) [m], faces (nf x 3) int32. *nv and *nf as in graspd_sdf_get_mesh: first
 * call with vertices = faces = NULL to get the counts; with buffers, in = each buffer's
 * capacity in ROWS (refused below the count, nothing written), out = the counts. */
GRASPD_API graspd_status graspd_hand_link_mesh(const graspd_hand* hand, int64_t link,
                                               double* vertices, int64_t* nv,
                                               int32_t* faces, int64_t* nf);

/* The URDF geometry elements (<collision> or <visual>, as chosen at creation; <visual> for a
 * link without <collision>) behind a
 * link's mesh, in URDF order. Primitives keep their exact shape here (the mesh holds their
 * tessellation: a sphere as 1,280 triangles); element k's triangles are faces
 * [face_begin, face_end) of graspd_hand_link_mesh, its vertices [vertex_begin, vertex_end). */
typedef enum graspd_shape_type {
  GRASPD_SHAPE_BOX = 0,
  GRASPD_SHAPE_CYLINDER = 1,
  GRASPD_SHAPE_SPHERE = 2,
  GRASPD_SHAPE_MESH = 3
} graspd_shape_type;

typedef struct graspd_link_shape {
  int type;                          /* graspd_shape_type */
  double size[3];                    /* box edge lengths [m] (boxes) */
  double radius;                     /* [m] (cylinders, spheres) */
  double length;                     /* [m] along the geometry frame's z (cylinders) */
  double scale[3];                   /* mesh scale as written in the URDF (meshes) */
  double pose[16];                   /* geometry frame in the link frame, row-major 4x4 */
  int64_t face_begin, face_end;      /* its faces in graspd_hand_link_mesh */
  int64_t vertex_begin, vertex_end;  /* its vertices there */
} graspd_link_shape;

/* First call with shapes = NULL: *n (out) = the link's element count. With shapes set, *n is in
 * and out: in, the capacity of shapes (refused, nothing written, when below the count); out,
 * the count. */
GRASPD_API graspd_status graspd_hand_link_shapes(const graspd_hand* hand, int64_t link,
                                                 graspd_link_shape* shapes, int64_t* n);

/*
 * Forward kinematics, batched over B configurations (OpenMP over the batch):
 * base (B x 7), q (B x num_dofs) -> link poses (B x num_links x 4 x 4), row-major
 * homogeneous transforms from link frame to object frame.
 */
GRASPD_API graspd_status graspd_hand_link_poses(const graspd_hand* hand, int64_t B,
                                                const double* base, const double* q,
                                                double* poses, int64_t poses_capacity);
/* Adjoint: adj_base: (B x 7) +=, adj_q: (B x num_dofs) +=, given adj_poses: (B x nl x 4 x 4). */
GRASPD_API graspd_status graspd_hand_link_poses_adj(const graspd_hand* hand, int64_t B,
                                                    const double* base, const double* q,
                                                    double* adj_base, double* adj_q,
                                                    const double* adj_poses);
/* Contact points in the object frame: points (B x np x 3) [m], normals (B x np x 3) or NULL. */
GRASPD_API graspd_status graspd_hand_points_world(const graspd_hand* hand, int64_t B,
                                                  const double* base, const double* q,
                                                  double* points, int64_t points_capacity,
                                                  double* normals, int64_t normals_capacity);
/* Adjoint: adj_base: (B x 7) +=, adj_q: (B x num_dofs) +=, given adj_points: (B x np x 3) and
 * adj_normals: (B x np x 3, or NULL). */
GRASPD_API graspd_status graspd_hand_points_world_adj(const graspd_hand* hand, int64_t B,
                                                      const double* base, const double* q,
                                                      double* adj_base, double* adj_q,
                                                      const double* adj_points,
                                                      const double* adj_normals);

/* ======================================================================== */
/* Contact forces (paper eqs. 3-6)                                           */
/* ======================================================================== */
typedef struct graspd_contact_params {
  double k_n;   /* normal stiffness [N/m] (1e6) */
  double k_f;   /* friction stiffness [N s/m] (1e8) */
  double mu;    /* Coulomb friction coefficient (0.8) */
  double alpha; /* leaky-gradient factor in [0, 1] (0.1): share of the normal-force
                   gradient passed through contacts that are not touching */
  double r;     /* level-set offset of the coarse-to-fine smoothing [m] (0) */
} graspd_contact_params;

GRASPD_API void graspd_contact_params_default(graspd_contact_params* p);

/*
 * Force on the object from each hand point: points (n x 3) [m] in the object frame,
 * velocities (n x 3) [m/s] of the object relative to the hand at each point (NULL =
 * zero), -> forces (n x 3) [N]; phi (n) [m] (phi - r at each point) may be NULL.
 *   d = phi(x) - r, n = grad phi / |grad phi|
 *   f_n = k_n min(d, 0) n
 *   f_t = -min(k_f |v_t|, mu |f_n|) v_t / |v_t|,  v_t = v - (v.n) n
 */
GRASPD_API graspd_status graspd_contact_forces(const graspd_sdf* sdf,
                                               const graspd_contact_params* params,
                                               const double* points, const double* velocities,
                                               int64_t n, double* forces, double* phi);
/* Adjoint with the leaky normal-force gradient: adj_points, adj_velocities: (n x 3,
 * may be NULL) +=, given adj_forces: (n x 3). With alpha = 0 it is the exact gradient. */
GRASPD_API graspd_status graspd_contact_forces_adj(const graspd_sdf* sdf,
                                                   const graspd_contact_params* params,
                                                   const double* points,
                                                   const double* velocities, int64_t n,
                                                   double* adj_points, double* adj_velocities,
                                                   const double* adj_forces);
/* Net wrench (6) about `center` (3, NULL = origin) [m] of forces (n x 3) [N] at points
 * (n x 3) [m]: (force [N], torque [N m]) = (sum f, sum (x - c) x f). */
GRASPD_API graspd_status graspd_wrench(const double* points, const double* forces, int64_t n,
                                       const double* center, double* wrench);
/* Adjoint: adj_points, adj_forces: (n x 3, each may be NULL) +=, given adj_wrench: (6). */
GRASPD_API graspd_status graspd_wrench_adj(const double* points, const double* forces,
                                           int64_t n, const double* center, double* adj_points,
                                           double* adj_forces, const double* adj_wrench);

/*
 * Fused hand -> contact pipeline, batched over B configurations: FK of the contact
 * points, SDF query, forces, and the net wrench about the object origin.
 * base (B x 7), q (B x num_dofs); twist (B x 6, NULL = zero): object linear velocity
 * [m/s] and angular velocity [rad/s] about the object origin, the hand static, so the
 * relative velocity at x is v + w x x. Outputs: forces (B x np x 3) [N] or NULL,
 * wrench (B x 6) or NULL, phi (B x np) [m] or NULL.
 */
GRASPD_API graspd_status graspd_hand_contact(const graspd_hand* hand, const graspd_sdf* sdf,
                                             const graspd_contact_params* params, int64_t B,
                                             const double* base, const double* q,
                                             const double* twist, double* forces,
                                             int64_t forces_capacity, double* wrench,
                                             double* phi, int64_t phi_capacity);
/* Adjoint of graspd_hand_contact: adj_base: (B x 7) +=, adj_q: (B x num_dofs) +=, given
 * adj_forces: (B x np x 3, or NULL) and adj_wrench: (B x 6, or NULL). If forces_out is not
 * NULL the forward forces (B x np x 3) are written too (one pass does both). */
GRASPD_API graspd_status graspd_hand_contact_adj(const graspd_hand* hand, const graspd_sdf* sdf,
                                                 const graspd_contact_params* params, int64_t B,
                                                 const double* base, const double* q,
                                                 const double* twist, double* adj_base,
                                                 double* adj_q, const double* adj_forces,
                                                 const double* adj_wrench, double* forces_out,
                                                 int64_t forces_out_capacity);

/*
 * Hand self-collision (paper L_inter): for every pair (a, b) of graspd_hand_collision_pairs,
 * the contact points of a are tested against the SDF grid of b. Returns the penalty
 * energy = sum_i (k_n min(phi_b(x_i) - m, 0))^2 / 2 [N^2] for each of B configurations, m the
 * hand's self_collision_margin [m] (graspd_hand_options).
 */
GRASPD_API graspd_status graspd_hand_self_collision(const graspd_hand* hand, double k_n, int64_t B,
                                                    const double* base, const double* q,
                                                    double* energy);
GRASPD_API graspd_status graspd_hand_self_collision_adj(const graspd_hand* hand, double k_n,
                                                        int64_t B, const double* base,
                                                        const double* q, double* adj_base,
                                                        double* adj_q, const double* adj_energy);
/* Number of link pairs checked for self-collision (*npairs, out), and the pairs
 * (npairs x 2) int32 link indices (a, b): the points of link a tested against the SDF of link b;
 * an unordered pair appears in both directions where both can be tested. pairs may be NULL
 * (ask the count first); pairs_capacity in elements (>= 2 npairs). The rule that picks them
 * (non-adjacent bodies, minus those touching at every pruning configuration, plus
 * extra_collision_pairs, minus remove_collision_pairs) is in docs/kinematics.md. */
GRASPD_API graspd_status graspd_hand_collision_pairs(const graspd_hand* hand, int64_t* npairs,
                                                     int32_t* pairs, int64_t pairs_capacity);
/* The self-collision pairs as unordered link pairs, each once: *npairs (out) and pairs
 * (npairs x 2) int32 link indices a < b (may be NULL: ask the count first; pairs_capacity in
 * elements, >= 2 npairs). The same rule as graspd_hand_collision_pairs, independent of the
 * contact points (a hand with n_points = 0 has them too): what the self_penetration metric
 * measures. */
GRASPD_API graspd_status graspd_hand_self_collision_link_pairs(const graspd_hand* hand, int64_t* npairs,
                                                               int32_t* pairs, int64_t pairs_capacity);

/* ======================================================================== */
/* Exact mesh queries (evaluation: the true mesh, not a grid)                 */
/* ======================================================================== */
typedef struct graspd_mesh graspd_mesh;

/* A triangle mesh with an AABB tree: vertices (nv x 3) [m], faces (nf x 3) int32. */
GRASPD_API graspd_status graspd_mesh_create(const double* vertices, int64_t nv, const int32_t* faces,
                                            int64_t nf, graspd_mesh** out);
/* Read with assimp (OBJ, STL, PLY, DAE, ...), vertices times `scale`. */
GRASPD_API graspd_status graspd_mesh_create_from_file(const char* path, double scale, graspd_mesh** out);
GRASPD_API void graspd_mesh_destroy(graspd_mesh* mesh);
/* The mesh's arrays, vertices (nv x 3) [m] and faces (nf x 3) int32; *nv and *nf as in
 * graspd_sdf_get_mesh: first call with vertices = faces = NULL to get the counts; with
 * buffers, in = each buffer's capacity in ROWS (refused below the count, nothing written),
 * out = the counts. */
GRASPD_API graspd_status graspd_mesh_get(const graspd_mesh* mesh, double* vertices, int64_t* nv,
                                         int32_t* faces, int64_t* nf);
/*
 * Exact signed distance [m] at points (n x 3): distance to the closest point of the
 * triangle soup, negative where the generalised winding number exceeds 1/2 (robust to
 * holes). Optional outputs (NULL to skip): closest (n x 3) [m], normal (n x 3) unit
 * normal of the closest triangle, face (n) its index. OpenMP over points.
 */
GRASPD_API graspd_status graspd_mesh_signed_distance(const graspd_mesh* mesh, const double* points, int64_t n,
                                                     double* phi, double* closest, double* normal,
                                                     int32_t* face);
/* Unsigned distance [m] and the closest point, normal, face (each output may be NULL but dist). */
GRASPD_API graspd_status graspd_mesh_closest(const graspd_mesh* mesh, const double* points, int64_t n,
                                             double* dist, double* closest, double* normal, int32_t* face);
/* Generalised winding number (n): ~1 inside, ~0 outside. */
GRASPD_API graspd_status graspd_mesh_winding_number(const graspd_mesh* mesh, const double* points, int64_t n,
                                                    double* w);

/* ======================================================================== */
/* Object dynamics and the simulation metric (paper sec. 3.1 and 3.4)        */
/* ======================================================================== */
typedef struct graspd_mass_properties {
  double volume;      /* [m^3] */
  double mass;        /* [kg] */
  double com[3];      /* [m] centre of mass, object frame */
  double inertia[9];  /* [kg m^2] 3 x 3 row-major, about com, object axes */
} graspd_mass_properties;

/* Mass properties of the mesh an SDF was built from, at uniform density [kg/m^3], by the
 * divergence theorem: exact for a closed mesh wound outward; GRASPD_ERR_INVALID_MESH when the
 * mesh encloses no positive volume (inward-wound, flat). */
GRASPD_API graspd_status graspd_sdf_mass_properties(const graspd_sdf* sdf, double density,
                                                    graspd_mass_properties* out);

typedef struct graspd_sim_params {
  double dt;          /* [s] step of the single semi-implicit Euler step (1e-5) */
  double mass;        /* [kg] (0.1) */
  double com[3];      /* [m] (0) */
  double inertia[9];  /* [kg m^2] about com, row-major (1e-4 I) */
  double gravity[3];  /* [m/s^2] external acceleration (0) */
  double length;      /* [m] speed norm sqrt(|v|^2 + length^2 |w|^2) (0.05) */
} graspd_sim_params;

GRASPD_API void graspd_sim_params_default(graspd_sim_params* p);

/* The object dynamics synthesis uses: p->mass = mass [kg], and com, inertia and length (the
 * radius of gyration, sqrt(trace(inertia) / (2 mass))) of a uniform solid of that mass: the
 * mesh's mass properties (graspd_sdf_mass_properties) scaled to mass, else, where it refuses
 * the mesh or there is none (a file saved without one), a solid box of the mesh bounds with
 * its centre as com. *used_box (may be NULL) = 1 when the box stood in. p->dt and p->gravity
 * are left as they are. */
GRASPD_API graspd_status graspd_sim_params_of_object(const graspd_sdf* sdf, double mass, graspd_sim_params* p,
                                                     int* used_box);

/*
 * L_grasp for B configurations: M simulations from initial object velocities
 * initial (M x 6) = (v_com [m/s], w [rad/s]); each takes one semi-implicit Euler step of the
 * object under the hand's contact forces (the hand static) and the external acceleration;
 * L_grasp (B) = mean over the simulations of the final speed. per_sim (B x M) may be NULL.
 */
GRASPD_API graspd_status graspd_grasp_metric(const graspd_hand* hand, const graspd_sdf* sdf,
                                             const graspd_contact_params* contact,
                                             const graspd_sim_params* sim, int64_t M,
                                             const double* initial, int64_t B, const double* base,
                                             const double* q, double* L, double* per_sim);
/* Adjoint: adj_base: (B x 7) +=, adj_q: (B x num_dofs) +=, given adj_L: (B). Leaky normal forces. */
GRASPD_API graspd_status graspd_grasp_metric_adj(const graspd_hand* hand, const graspd_sdf* sdf,
                                                 const graspd_contact_params* contact,
                                                 const graspd_sim_params* sim, int64_t M,
                                                 const double* initial, int64_t B, const double* base,
                                                 const double* q, double* adj_base, double* adj_q,
                                                 const double* adj_L);

/* ======================================================================== */
/* Grasp synthesis (paper sec. 3.4-3.5, appendix A.2, A.7; docs/method.md)   */
/* ======================================================================== */

/* Loss terms, in this order in every terms array (GRASPD_NUM_TERMS). */
#define GRASPD_TERM_TASK 0  /* relaxed task loss: mean final speed / v_ref, prescribed forces */
#define GRASPD_TERM_PHYS 1  /* physics violation || |f_n(q)| - lambda || / F_ref */
#define GRASPD_TERM_RANGE 2 /* || q - mid-range || over bounded joints [rad] */
#define GRASPD_TERM_LIMIT 3 /* sum of joint-limit violations [rad] */
#define GRASPD_TERM_INTER 4 /* || self-collision forces || / F_ref */
#define GRASPD_TERM_GRASP 5 /* L_grasp / v_ref with the real contact forces */
#define GRASPD_NUM_TERMS 6

/* Name of loss term k in [0, GRASPD_NUM_TERMS) ("task", "phys", "range", "limit", "inter",
 * "grasp"), NULL outside: the one table of the names (Python and the CLI read it here). */
GRASPD_API const char* graspd_term_name(int k);

/* Named sets of initial object velocities for the synthesis simulations, rows of
 * (v_com [m/s], w [rad/s]), at rest first (docs/method.md#disturbances):
 *   "axes"       rest and |v| = 0.0173 m/s along +-x, +-y, +-z (7 rows; the default)
 *   "axes+spin"  "axes" plus spins about +-x, +-y, +-z of |w| = 0.0173 / length (13 rows)
 *   "paper"      rest and +-0.01 (1, 1, 1) m/s, the paper's (3 rows)
 *   "diagonals"  rest and 0.01 (+-1, +-1, +-1) m/s (9 rows)
 * length [m]: the object's radius of gyration (graspd_sim_params.length), read only by
 * "axes+spin" (finite, > 0 there). out (capacity x 6) may be NULL to ask the count;
 * *n: capacity in rows in, rows of the set out. Fails with INVALID_ARGUMENT for an unknown
 * name (the message lists the known ones) or a capacity below the set's rows (*n then says
 * how many are needed).
 * graspd_disturbance_name(i): name of set i (i from 0), NULL past the last. */
GRASPD_API graspd_status graspd_disturbances(const char* name, double length, double* out, int64_t* n);
GRASPD_API const char* graspd_disturbance_name(int64_t i);

/* The palm and open pose of a hand (synthesis initialisation). */
typedef struct graspd_hand_frame {
  int64_t palm_link;  /* link index */
  double center[3];   /* [m] palm-link frame, on the palm's inner face */
  double normal[3];   /* unit, palm-link frame, out of the palm */
  double finger[3];   /* unit, orthogonal to normal, toward the fingertips */
} graspd_hand_frame;

/* Defaults derived from the kinematics alone; open_q (capacity open_q_capacity >= num_dofs) [rad or
 * m] gets the open pose (INVALID_ARGUMENT when it holds fewer). */
GRASPD_API graspd_status graspd_hand_frame_default(const graspd_hand* hand, graspd_hand_frame* out,
                                                   double* open_q, int64_t open_q_capacity);
/* The defaults overridden by a hand-spec XML file (docs/method.md#hand-spec); open_q as above. */
GRASPD_API graspd_status graspd_hand_frame_from_spec(const graspd_hand* hand, const char* spec_path,
                                                     graspd_hand_frame* out, double* open_q, int64_t open_q_capacity);

/* Roles of a degree of freedom in the inferred hand model (graspd_hand_inferred). */
#define GRASPD_DOF_CLOSE 0    /* flexes a finger toward the grasp, or moves a gripper jaw */
#define GRASPD_DOF_SPREAD 1   /* turns a finger about the palm normal or its own axis (kept neutral) */
#define GRASPD_DOF_OPPOSE 2   /* turns a thumb (a chain pointing away from the fingers) about such an axis */
#define GRASPD_DOF_INACTIVE 3 /* moves no fingertip */

/* The hand model inferred from the URDF alone (docs/method.md#hand-model), which
 * graspd_hand_frame_default also returns the palm and open pose of. Per degree of freedom,
 * each with its capacity in elements (>= num_dofs), any may be NULL: close_sign (num_dofs)
 * +1 when closing raises q, -1 when it lowers it, 0 for no closing dof; role (num_dofs) one
 * of GRASPD_DOF_*; closed_q (num_dofs) [rad or m] the closed shape (closing dofs at their
 * closing limit, the others as in the open pose). size [m]: palm centre to the farthest
 * contact point at the open pose; gripper: 1 when the fingers close toward each other (the
 * hand approaches along them), 0 when they close over the palm; either may be NULL. */
GRASPD_API graspd_status graspd_hand_inferred(const graspd_hand* hand, int32_t* close_sign,
                                              int64_t close_sign_capacity, int32_t* role, int64_t role_capacity,
                                              double* closed_q, int64_t closed_q_capacity, double* size,
                                              int32_t* gripper);

/* Pre-grasp and squeeze poses (docs/method.md#pre-grasp-and-squeeze). The way of a closing dof
 * (graspd_hand_inferred's close_sign) is from the grasp to its opening limit (a quarter turn,
 * or 5 cm, where that side is unbounded); a finger is the closing dofs that move a common link.
 * Pre-grasp: each finger opens the smallest share (open_min, open_min + open_step, ..., 1) of
 * its way that leaves none of its contact points inside the object. Squeeze: every closing
 * dof moves squeeze x its way the other way; a finger whose contact points then travel less
 * than squeeze_travel from the grasp moves instead toward its closing limits (its dofs by one
 * share of their remaining range) until they travel squeeze_travel, or to the limits. Both
 * clamped into the joint limits. ABI 0.8.0 added squeeze_travel. */
typedef struct graspd_approach_options {
  double open_min;  /* smallest share of the way a finger opens (0.05) */
  double open_step; /* the shares tried step by this (0.05) */
  double clearance; /* [m] a finger's points' smallest signed distance must reach this (0) */
  double squeeze;   /* share of the way the squeeze closes past the grasp (0.4) */
  double squeeze_travel; /* [m] the least travel of a finger's contact points in a squeeze (0.02; 0: off; squeeze 0: none) */
} graspd_approach_options;

GRASPD_API void graspd_approach_options_default(graspd_approach_options* o);

/* B grasps: base (B x 7) root pose in the object frame (position [m], quaternion x, y, z, w),
 * q (B x num_dofs) [rad or m]. Outputs, each capacity in elements >= B num_dofs: pregrasp,
 * squeeze (B x num_dofs) [rad or m]. open_fraction (B): the largest share a finger opened (1
 * when one could not clear); depth (B x 2) [m] >= 0: the deepest finger contact point inside
 * the object at the pre-grasp and at the grasp (grid values); either may be NULL. options
 * NULL: the defaults. */
GRASPD_API graspd_status graspd_grasp_approach(const graspd_hand* hand, const graspd_sdf* sdf,
                                               const graspd_approach_options* options, int64_t B,
                                               const double* base, const double* q, double* pregrasp,
                                               int64_t pregrasp_capacity, double* squeeze, int64_t squeeze_capacity,
                                               double* open_fraction, double* depth);

/* The simulation set-up shared by the energy and the synthesis. */
typedef struct graspd_energy_setup {
  graspd_contact_params contact; /* k_n, k_f, mu, alpha; r: level-set offset [m] (synthesis: a standing
                                    offset, the coarse-to-fine radius added to it) */
  graspd_sim_params sim;         /* object dynamics */
  int64_t num_sims;              /* M */
  const double* initial;         /* (M x 6) initial (v_com [m/s], w [rad/s]) per simulation; when
                                    relaxed, at most 16 besides rest, an opposite pair counting once */
  int relaxed;                   /* 1: parameters carry the prescribed forces lambda */
} graspd_energy_setup;

/* Length of one grasp's parameter vector: 7 + num_dofs (+ num_points when relaxed):
 *   [0, 3) base position [m] | [3, 7) base quaternion (x, y, z, w) | [7, 7 + nd) joints
 *   | [7 + nd, + np) lambda_i >= 0, prescribed normal-force magnitudes [N].
 * Scales: v_ref = the largest initial speed, F_ref = mass v_ref / dt. */
GRASPD_API graspd_status graspd_energy_num_params(const graspd_hand* hand, const graspd_energy_setup* setup,
                                                  int64_t* out);
/* v_ref [m/s] and F_ref [N] of a set-up. */
GRASPD_API graspd_status graspd_energy_scales(const graspd_energy_setup* setup, double* v_ref, double* F_ref);

/*
 * The objective for B parameter vectors params (B x n): terms (B x GRASPD_NUM_TERMS) and,
 * when grad (B x n) is not NULL, the gradient of sum_k weights[k] terms[k] (weights:
 * GRASPD_NUM_TERMS). GRASPD_TERM_GRASP is computed only when its weight is nonzero or
 * with_grasp is 1 (it costs M contact passes); TASK and PHYS are 0 unless relaxed.
 */
GRASPD_API graspd_status graspd_energy(const graspd_hand* hand, const graspd_sdf* sdf,
                                       const graspd_energy_setup* setup, int64_t B, const double* params,
                                       const double* weights, int with_grasp, double* terms, double* grad);

typedef struct graspd_synth_options {
  int64_t steps;            /* optimiser steps (7000) */
  double c2f_fraction;      /* share of steps over which the schedule's r falls linearly to 0 (5/7) */
  double c2f_margin;        /* [m] r0 = initial hand-object distance - margin (0.01) */
  int coarse_to_fine;       /* 1: the paper's schedule; 0 (default): r = setup's contact.r throughout */
  double lr_pose;           /* Adamax learning rate, base pose and joints (3e-3) */
  double lr_force;          /* Adamax learning rate, lambda [N] (1e-2) */
  double lr_multiplier;     /* MDMM multiplier ascent rate (1e-2) */
  double c_task;            /* [m/s] constraint L_task < c_task (1e-4) */
  double c_limit;           /* [rad] constraint L_limit < c_limit (1e-4) */
  double damping;           /* MDMM damping (1.0) */
  double w_range;           /* weight of L_range (1e-2) */
  double w_inter;           /* weight of L_inter (1.0) */
  double approach_distance; /* [m] initial palm centre distance along the approach; 0 (default):
                               from the hand (docs/method.md#initialisation) */
  int64_t history_every;    /* record the terms and the hand every k steps (0: never) */
  int project_limits;       /* 1: clamp joints into their limits after every step (1) */
  int threads;              /* OpenMP threads of this call (0: the calling thread's default,
                               graspd_set_num_threads) */
  int64_t candidates;       /* candidates started per returned grasp (docs/method.md#candidates) */
  double candidate_fraction; /* share of the steps every candidate runs before the best goes on
                                (0.25; docs/method.md#candidates) */
  int64_t object_points;    /* object surface points L_inter keeps out of the links (0, the
                               default: none; 2048 measured: docs/method.md#object-points-inside-the-hand) */
  double object_margin;     /* [m] depth inside a link an object point reaches without cost (0.003) */
  int64_t finalists;        /* screened candidates that run to the end, 1 to candidates (larger: all);
                               the one with the lowest final task term is the grasp
                               (docs/method.md#candidates) */
} graspd_synth_options;

GRASPD_API void graspd_synth_options_default(graspd_synth_options* o);

/* Progress callback: steps done over all grasps, and the total; return nonzero to cancel
 * (the call then fails with GRASPD_ERR_CANCELLED soon after). Called about every 1% from
 * whichever worker thread passes the mark (one of graspd_synthesize's OpenMP threads, the
 * calling thread among them: not always the caller's), never two calls at once; then once
 * from the calling thread when all grasps are done (done == total; its answer is ignored).
 * A callback that meets an error of its own (a Python exception, Ctrl-C) returns nonzero. */
typedef int (*graspd_progress_fn)(int64_t done, int64_t total, void* user);

/* Seed of candidate c (>= 0) of the grasp started from `seed` (c = 0: seed itself): with
 * options.candidates = P, graspd_synthesize starts candidates 0..P-1 of every grasp
 * (docs/method.md#candidates). */
GRASPD_API uint64_t graspd_synth_candidate_seed(uint64_t seed, int64_t c);

/* Initial hand parameters out (N x (7 + num_dofs)): base pose and joints, for seeds (N):
 * appendix A.2 initialisation (a gripper: the best of 4 rolls, its jaws across the object's
 * narrow side; docs/method.md#initialisation), as graspd_synthesize starts its candidates;
 * out_capacity >= N (7 + num_dofs) elements. */
GRASPD_API graspd_status graspd_synth_initial(const graspd_hand* hand, const graspd_sdf* sdf,
                                              const graspd_hand_frame* frame, const double* open_q,
                                              double approach_distance, int64_t N, const uint64_t* seeds,
                                              double* out, int64_t out_capacity);

/*
 * N grasps from seeds (N), in parallel; each depends only on its seed. Outputs: params
 * (N x n, n from graspd_energy_num_params; params_capacity >= N n elements), terms (N x
 * GRASPD_NUM_TERMS) at the setup's contact.r (GRASP always computed), r0 (N) [m] initial radius
 * (the schedule's, added to contact.r) or NULL,
 * history (N x H x (1 + GRASPD_NUM_TERMS + 7 + num_dofs) = N x H x (14 + num_dofs), H =
 * steps / history_every (0 when history_every is 0): the step, the terms during that step,
 * then the base pose and joints after it; history_capacity >= N H (14 + num_dofs)
 * elements) or NULL. The capacities are checked before any step is taken. progress may be
 * NULL.
 */
GRASPD_API graspd_status graspd_synthesize(const graspd_hand* hand, const graspd_sdf* sdf,
                                           const graspd_hand_frame* frame, const double* open_q,
                                           const graspd_energy_setup* setup, const graspd_synth_options* options,
                                           int64_t N, const uint64_t* seeds, double* params,
                                           int64_t params_capacity, double* terms, double* r0, double* history,
                                           int64_t history_capacity, graspd_progress_fn progress, void* user);

/* ======================================================================== */
/* Objects from depth images and point clouds (docs/depth.md)                */
/* ======================================================================== */
/*
 * Fuse N depth images into an object: depth (N x H x W) float32 z-depth [m], 0 = missing;
 * masks (N x H x W) uint8 segmentation or NULL: 0 = not the object (background, seen through
 * whatever the depth says), else the object (a 0 depth there is dropout: no information);
 * intrinsics (N x 4) = fx, fy, cx, cy [px] (OpenCV pinhole: x right, y down, z forward,
 * pixel (row r, column c) looks along ((c - cx)/fx, (r - cy)/fy, 1)); poses (N x 16)
 * row-major 4x4 camera-to-object transforms [m]; bounds (6) = lo, hi [m] of the region to
 * fuse; resolution: nodes along its longest side; trunc [m] (0: 3 node spacings); plane (4,
 * or NULL) = (n, d): the support plane n . x + d = 0, free space where n . x + d < 0;
 * missing_is_free (without masks): 1 = a missing pixel with no valid depth within 1 pixel
 * shows background (masked to 0: the silhouette carves), 0 = it tells nothing (dropout).
 * Truncated signed distances with visual-hull carving (with masks or missing_is_free: a node
 * any view sees through, in front of its depth by more than trunc or on background, is free;
 * docs/depth.md), a watertight mesh of the fused surface,
 * then its SDF grid (sdf_resolution cells along the longest axis, 0 = resolution; padding
 * [m]) as graspd_sdf_create_from_arrays builds; graspd_sdf_get_mesh returns the fused mesh.
 */
GRASPD_API graspd_status graspd_sdf_create_from_depth(const float* depth, const uint8_t* masks, int64_t N, int64_t H,
                                                      int64_t W, const double* intrinsics, const double* poses,
                                                      const double* bounds, int64_t resolution, double trunc,
                                                      const double* plane, int missing_is_free,
                                                      int64_t sdf_resolution, double padding, graspd_sdf** out);
/* The fused field alone (the TSDF with carving, before meshing), same inputs: dims (3) nodes,
 * origin (3) [m] and spacing [m] of the node grid, values (dims[2] x dims[1] x dims[0], x
 * fastest) [m], negative inside, |value| <= trunc; values may be NULL to get the sizes first;
 * values_capacity: floats values holds (refused, nothing written, below the field's size). */
GRASPD_API graspd_status graspd_depth_fuse_field(const float* depth, const uint8_t* masks, int64_t N, int64_t H,
                                                 int64_t W, const double* intrinsics, const double* poses,
                                                 const double* bounds, int64_t resolution, double trunc,
                                                 const double* plane, int missing_is_free, int64_t* dims,
                                                 double* origin, double* spacing, float* values,
                                                 int64_t values_capacity);
/* The same from oriented points (n x 3) [m] and outward normals (n x 3); the inside is found
 * by a flood fill from the bounds that the fused surface stops (points closer than ~trunc). */
GRASPD_API graspd_status graspd_sdf_create_from_points(const double* points, const double* normals, int64_t n,
                                                       const double* bounds, int64_t resolution, double trunc,
                                                       const double* plane, int64_t sdf_resolution, double padding,
                                                       graspd_sdf** out);
/* Render a mesh's depth (H x W) float32 z-depth [m] (0 where rays miss) and optionally its
 * outward unit normals in the camera frame (H x W x 3, or NULL), for a camera with
 * intrinsics (4) and camera-to-object pose (16) as above (exact ray casts against the triangles). */
GRASPD_API graspd_status graspd_mesh_render_depth(const graspd_mesh* mesh, int64_t H, int64_t W,
                                                  const double* intrinsics, const double* pose, float* depth,
                                                  float* normals);

#ifdef __cplusplus
}
#endif
#endif /* GRASPD_GRASPD_H */
