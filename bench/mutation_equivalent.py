"""The survivors of bench/mutation.py read and found equivalent: the module's results (its numbers, verdicts,
exceptions and the files a user reads) are the same; where anything else differs (a RuntimeWarning numpy would
print for a division whose result is then masked, the bytes of an internal file) the reason says so.  Four
survivors change a number below a tolerance the model states, not to the bit (which nearly parallel segments take
the parallel branch, where Newton stops): their reasons say by how much.

By module (its file's stem) and mutant (mutmut's name, numbered per function from the module's source at the
commit of its recorded run: a survivor's number means that mutant only while the source is unchanged), with why.
"""

#: The reason of every errstate survivor
ERRSTATE = (
    "errstate: only whether numpy prints a RuntimeWarning for a division whose result is then masked or replaced; "
    "the same numbers"
)

#: Survivors read and found equivalent (the module's results the same), with why, by module and
#: mutant: the report says so beside each
EQUIVALENT = {
    "usable_set": {
        "x_check_alphas__mutmut_4": "every item is checked a number first: as object or not, the same floats",
        "x_check_alphas__mutmut_6": "the same as _4",
        "x_check_alphas__mutmut_17": "astype(None) is float64",
        "x_rotation_words__mutmut_20": "all steps equal the first iff all equal the second",
        "x_true_errors__mutmut_12": "the rotation is the loop's last item: break ends it as continue does",
        "x_true_errors__mutmut_14": "astype(None) is float64",
        "x_true_errors__mutmut_15": "astype(None) is float64",
    },
    "cylinders": {
        "x_bounding_box__mutmut_18": "a box a row wider takes in points outside the set: no distance changes",
        "x_bounding_box__mutmut_25": "the same as _18, a column",
        "x__below_table__mutmut_5": "one more k gives sums above n only: the table up to n is the same",
        "x__below_table__mutmut_15": "float64 holds these whole numbers exactly, and int() reads them back",
        "x__below_table__mutmut_17": "the same as _15",
        "x__below_table__mutmut_23": "table[0] is read only outside the set, never as a non-empty layer's largest",
        "x__below_table__mutmut_32": 'side="left" is the default of searchsorted',
        "x__table_for__mutmut_6": "a larger table: its entries up to n are the same",
    },
    "rotation_range": {
        "x_fold_rotations__mutmut_36": "the angles are numbers: from_degrees gives the same floats from any dtype",
        "x_fold_rotations__mutmut_38": "the same as _36",
        "x__saved_pieces__mutmut_10": "the point indices are int64 already: the same bytes",
        "x__saved_pieces__mutmut_12": "the same as _10",
        "x__saved_pieces__mutmut_15": "a folder name one hex digit longer: as unique, as found again",
        "x_verify_rotations__mutmut_1": "every caller passes workers",
        "x_verify_rotations__mutmut_2": "quiet: the progress bar only",
        "x_verify_rotations__mutmut_10": "the same as fold_rotations _36",
        "x_verify_rotations__mutmut_12": "the same as fold_rotations _36",
        "x_fold_rotations__mutmut_21": "the three coordinates are 1-D arrays of one length: stacked on axis 1 or -1, "
        "the same (n, 3) array",
        "x__read_piece__mutmut_3": 'a damaged file: "" is falsy like None, so the piece is discarded and recomputed',
        "x__read_piece__mutmut_10": "every piece this module saves holds 1-D arrays: shape[:2] is shape[:1]",
        "x_verify_rotations__mutmut_33": "the answer before a halving is only read when closing: computed always, the "
        "same verdicts (answers has no side effect)",
    },
    # fit.py as at ebd528b (its mutants renumbered since e947193)
    "fit": {
        "x__answer__mutmut_11": "an unreachable pose's errors are NaN: np.max of them is NaN, as stated without it",
        **{
            f"x__answer__mutmut_{k}": "a pose out of reach or singular has NaN errors (outside the theoretical "
            "workspace) and a delta3 no rotation errors: np.max of them is the NaN stated without it"
            for k in (15, 30, 33)
        },
        **{f"x__answer__mutmut_{k}": 'float("NAN") is NaN' for k in (20, 36, 46)},
        "x__answer__mutmut_58": "no pose has code 8: the extra k adds no entry",
        "x__codes__mutmut_6": "only a platform that turns has its rotation errors bounded or maxed; this one does not",
        "x__codes__mutmut_14": "errstate(invalid=None) changes warnings only",
        "x__codes__mutmut_18": "bad is all False before: = and |= give the same",
        "x__codes__mutmut_46": "the codes' dtype: the same comparisons and counts (the array is not returned)",
        "x__codes__mutmut_48": "the same as _46",
        "x__failing_points__mutmut_8": "numpy reads a negative size as the unknown one: reshape(-2, n) is (-1, n)",
        "x__evaluate__mutmut_11": "dtype=None is float64",
        "x__evaluate__mutmut_20": 'nonlinear="all" is the default',
        "x__evaluate__mutmut_21": "the capability computed at every pose, not only where asked: the same verdicts",
        "x__pose_words__mutmut_1": "every caller passes turns",
        "x__nearest_bound__mutmut_1": "every caller passes turns",
        "x_fit_cylinder__mutmut_24": "local_pool checks the workers again before any pose is evaluated",
        "x_write_fit__mutmut_1": "every caller passes the step",
        "x_write_fit__mutmut_4": "quiet: the progress and the symlink's note only",
        "x_write_fit__mutmut_5": "local_pool checks the workers again before any pose is evaluated",
        "x_write_fit__mutmut_23": "no scheduler: the same local run (a cluster's run is the local one byte for byte)",
        **{
            f"x_write_fit__mutmut_{k}": "the folder's install refuses a file of the user's by itself: the same error"
            for k in (33, 34)
        },
        "x_write_fit__mutmut_35": "quiet=None is falsy: the same note",
        "x_write_fit__mutmut_46": "quiet=None is falsy: the progress bar only",
        "x_write_fit__mutmut_47": "stop_at_failure=None is falsy",
        **{
            f"x_write_fit__mutmut_{k}": "where the poses are evaluated (workers, client, pool): the same values"
            for k in (36, 37, 38, 39, 58, 59, 60, 61, 62, 63)
        },
        **{f"x_write_fit__mutmut_{k}": "the JSON's layout: the same document" for k in (74, 76, 77)},
    },
    # usable.py as at 2eb4a1d (its _answer as at b216fbf, where it passes quiet on)
    "usable": {
        **{
            f"x__answer__mutmut_{k}": "where the poses are evaluated (workers, client, pool): the same values"
            for k in (5, 7, 16)
        },
        **{
            f"x_{f}__mutmut_{k}": "every caller passes the step"
            for f in ("usable_cylinder", "write_usable")
            for k in (1,)
        },
        "x_usable_cylinder__mutmut_2": "quiet: the progress bar only",
        "x_write_usable__mutmut_2": "quiet: the progress and the folder's notes only",
        "x_write_usable__mutmut_7": "local_pool checks the workers again before any pose is evaluated",
        "x_write_usable__mutmut_36": "no scheduler in the fast tests: the same local run (a cluster's is "
        "byte-identical, test_convex_grids' slow test)",
        "x_write_usable__mutmut_46": "quiet=None is falsy: the same notes",
        **{
            f"x_write_usable__mutmut_{k}": "where the poses are evaluated (workers, client): the same values"
            for k in (67, 68)
        },
        **{f"x_write_usable__mutmut_{k}": "quiet: the progress and the folder's notes only" for k in (69, 115, 117)},
        **{f"x_write_usable__mutmut_{k}": "the JSON's layout: the same document" for k in (88, 90, 91)},
        **{f"x_usable_cylinder__mutmut_{k}": "where the poses are evaluated: the same values" for k in (34, 35, 36)},
        **{f"x_cylinder_of__mutmut_{k}": 'float("NAN") is NaN' for k in (109, 118)},
        **{
            f"x_cylinder_of__mutmut_{k}": "the sizes are checked by _prepare first, with the same words: this check "
            "never fails"
            for k in (82, 85, 86, 88, 91, 92)
        },
        "x_cylinder_of__mutmut_146": "the front's default is the empty list",
        "x_cylinder_of__mutmut_256": "meshgrid's other layout lists the same cells in another order: the same worst "
        "error, and the mean's sums in another order (a last-bit difference at most)",
        **{
            f"x__answer__mutmut_{k}": "where the cylinder's poses are evaluated (workers, client, pool): the same "
            "values"
            for k in (115, 116, 117, 130, 131, 132)
        },
    },
    # dynamics.py as at 5750018
    "dynamics": {
        "x__dot__mutmut_8": "einsum's subscripts: K is a label as k is",
        **{
            f"x__prepared__mutmut_{k}": "the poses are numbers: their shape is the same from any dtype"
            for k in (11, 13)
        },
        "x__solve_transposed__mutmut_29": "None written into the float output is NaN",
        **{
            f"x__solve_transposed__mutmut_{k}": "the forces come from the platform's motion alone, checked finite: "
            "f is never NaN, and the same poses are solved"
            for k in (9, 16)
        },
        "x__torques__mutmut_8": "a platform that does not turn has no rotational acceleration: its inertia times 0",
        "x__torques__mutmut_10": "the same as _8",
        **{f"x__torques__mutmut_{k}": "3:5 of a 4-column array is 3:4" for k in (46, 97, 99)},
        "x__torques__mutmut_67": "zeros_like of either column: the same shape",
        **{f"x__torques__mutmut_{k}": "errstate changes warnings only" for k in (117, 118, 119, 120)},
    },
    # candidate.py as at edbe762 (its _capable as at af923c9)
    "candidate": {
        "x__evaluate__mutmut_5": 'float("NAN") is NaN',
        "x__evaluate__mutmut_59": "workers=1 left out: fit_cylinder's default is 1",
        **{
            f"x__evaluate__mutmut_{k}": "on these two paths the task has a cylinder: _capable reads its fit's worst "
            "capability and never the robot"
            for k in (122, 136)
        },
        "x__capable__mutmut_24": "workers=1 left out: worst_capability's default is 1",
        "x__capable__mutmut_37": 'float("NAN") is NaN',
    },
    # synthesis.py as at edbe762
    "synthesis": {
        **{
            f"xǁEvaluationLogǁ{f}__mutmut_{k}": "the key's text is another, the same in every run of this version "
            "(its parts are in the same order each time): the same lookups"
            for f, ks in (("__init__", (5, 7, 8, 9, 10, 11, 12)), ("key", (3, 5, 6, 7, 9, 10, 11, 12, 13)))
            for k in ks
        },
        **{
            f"xǁEvaluationLogǁput__mutmut_{k}": "the line's keys in another order: the same document read back"
            for k in (3, 6, 12)
        },
        "x_search__mutmut_1": "run() checks the workers before any design is evaluated, with the same words",
        "x_version__mutmut_3": "installed distributions are found whatever the case of their name",
        "xǁEvaluationLogǁput__mutmut_4": "allow_nan=None is falsy: NaN refused as with False",
        **{f"x_search__mutmut_{k}": "verbose None or absent is pymoo's False" for k in (24, 28)},
        **{f"x_search__mutmut_{k}": 'pymoo reads its keys whatever their case ("x" is "X")' for k in (46, 88)},
        **{f"x_search__mutmut_{k}": "the rounded designs are floats: the same array" for k in (54, 56)},
        **{f"x_rank_front__mutmut_{k}": "np.full of a whole number is whole already" for k in (10, 13)},
        **{
            f"x_rank_front__mutmut_{k}": "the layers are only compared: another increasing numbering, the same "
            "order (the feasible first by the first key)"
            for k in (20, 28)
        },
        **{
            f"x_rank_front__mutmut_{k}": "a task has at least one objective: the other branch is never taken"
            for k in (31, 34)
        },
        **{
            f"x_rank_front__mutmut_{k}": "an infeasible design's layer is n, after every feasible one's: the "
            "feasibility flag orders nothing the layer does not"
            for k in (41, 43, 44)
        },
    },
    "belt": {
        "x_anchor_layer__mutmut_3": "the layers are floats already (a grid's), and ints would compare the same",
        "x_anchor_layer__mutmut_5": "the same as _3",
        "x_anchor_layer__mutmut_8": "< for <= differs only at a layer exactly a billionth below the pick height",
        "x_anchor_layer__mutmut_26": "<= for < differs only at a layer exactly a step (less 1e-12) above it",
    },
    # kinematics.py as at 3792fd4 (the numpy twin of _kernel_ik)
    "kinematics": {
        "x__chains__mutmut_15": "poses have 4 columns: X[..., 3:5] is X[..., 3:4]",
        **{f"x__chains__mutmut_{k}": "einsum's labels in capitals: the same contraction" for k in (40, 55)},
        **{f"x_jacobians__mutmut_{k}": "einsum's labels in capitals: the same contraction" for k in (66, 77)},
        **{f"x__chains__mutmut_{k}": "errstate(None) or its default changes warnings only" for k in (70, 71, 72, 73)},
        "x__chains__mutmut_85": "< for <= at |k / rho| exactly 1 (arm and forearm exactly in line): no pose lands "
        "there, and it would be serial-singular anyway",
        "x__chains__mutmut_88": "rho = 0 gives k / 0 = +-inf or NaN: no reach either way",
        **{
            f"x__chains__mutmut_{k}": "the clip only matters where reach is False and theta NaN"
            for k in (114, 115, 120, 121)
        },
        "x_jacobians__mutmut_51": "zeros_like of another column of c: the same shape, the same zeros",
        "x_jacobians__mutmut_82": "<= for < at |J_theta| exactly the threshold: no pose lands there",
        **{
            f"x_inverse_jacobian__mutmut_{k}": "want_theta decides only whether the kernel also returns the angles; "
            "K is the same"
            for k in (9, 13, 14)
        },
    },
    # task_cylinder.py as at 0895108
    "task_cylinder": {
        "x_cylinder_points__mutmut_45": "the rim's count: ceil(x + 1e-9) and ceil(x - 1e-9) differ only where 2 pi R "
        "/ step is within a billionth of a whole number",
        **{
            f"x_cylinder_points__mutmut_{k}": "a row of grid candidates one step further out: outside the disc, "
            "filtered out"
            for k in (84, 91)
        },
        **{
            f"x_cylinder_points__mutmut_{k}": "< for <= (or the reverse) at a point exactly on a tolerance's edge "
            "(R^2 (1 + 1e-12), 1e-9 mm): no point lies there"
            for k in (102, 131, 145)
        },
        "x_cylinder_points__mutmut_166": "max(layers, 2) differs only for one layer between top and bottom, whose "
        "last z is set to the bottom anyway",
    },
    # cylinder_capability.py as at 6fa7b47
    # forward.py as at a148c11
    "forward": {
        "x__wrap__mutmut_3": "(d - pi) and (d + pi) differ by 2 pi: the same remainder modulo 2 pi",
        "x_forward_kinematics__mutmut_171": "the step's size with the turn's step (rad) among the translations' "
        "max (mm) / scale (1180 mm): at most |d alpha| / 1180 more, which changes the stop only where the size is "
        "within 0.1% of FK_TOL = 1e-11; there Newton takes one more step, that moves the pose by about the size's "
        "square (1e-22 of the scale), below its last bit: the same verdict, one more in `steps` (a count for "
        "diagnosis no answer reads)",
        **{
            f"x_forward_kinematics__mutmut_{k}": "as_poses gives floats already, and float angles; theta as given "
            "is only subtracted from floats"
            for k in (12, 14, 26, 28)
        },
        **{
            f"x_forward_kinematics__mutmut_{k}": "X0 only stands in for a failed pose whose K the outer where "
            "discards: None there is NaN after the float conversion, the same verdicts"
            for k in (16, 202)
        },
        **{
            f"x{f}__mutmut_{k}": "numpy reads any negative size as the one unknown dimension"
            for f, k in (
                ("_forward_kinematics", 22),
                ("_forward_kinematics", 45),
                ("_forward_kinematics", 52),
                ("_nonlinear_errors_numpy", 12),
            )
        },
        **{
            f"x{f}__mutmut_{k}": "the arrays are 2-D: axis 1 is axis -1"
            for f, k in (
                ("_forward_kinematics", 70),
                ("_forward_kinematics", 100),
                ("_forward_kinematics", 141),
                ("_forward_kinematics", 154),
                ("_forward_kinematics", 172),
                ("_nonlinear_errors_numpy", 56),
                ("_nonlinear_errors_numpy", 117),
                ("_nonlinear_errors_numpy", 137),
                ("_nonlinear_errors_numpy", 150),
            )
        },
        **{
            f"x{f}__mutmut_{k}": ERRSTATE
            for f, k in (
                ("_forward_kinematics", 56),
                ("_forward_kinematics", 111),
                ("_forward_kinematics", 185),
                ("__delta3_errors", 36),
                ("_nonlinear_errors_numpy", 64),
                ("_nonlinear_errors_numpy", 178),
                ("_nonlinear_errors_numpy", 179),
                ("_nonlinear_errors_numpy", 180),
                ("_nonlinear_errors_numpy", 181),
            )
        },
        "x_forward_kinematics__mutmut_97": "where the angles are finite and K is not (a serial singularity), the step "
        "by the NaN K is NaN: not good, as not ok",
        "x_forward_kinematics__mutmut_133": "the right-hand side of a row that is not ok: its step is never taken",
        "x_forward_kinematics__mutmut_138": "a row that is not ok takes a zero step and is called converged, then "
        "fails the assembly-mode test (its det K is NaN): the same verdict",
        "x_forward_kinematics__mutmut_139": "a finite K of an ok row gives a finite step (a singular K would raise "
        "in solve before): every row's step is finite, all(None) is all(-1)",
        "x_forward_kinematics__mutmut_178": "a step exactly at FK_TOL: the tolerance's edge",
        "x_forward_kinematics__mutmut_181": "None written into a bool array is False",
        "x_forward_kinematics__mutmut_213": "None written into a float array is NaN",
        **{f"x__delta3_errors__mutmut_{k}": "X is float already" for k in (11, 13)},
        "x__delta3_errors__mutmut_43": "an error exactly at LINEAR_TOL: the tolerance's edge",
        "x_nonlinear_errors_numpy__mutmut_53": "finite angles with a NaN K (a serial singularity) give NaN corners' "
        "starts: forward kinematics fails, solved is False all the same",
        "x_nonlinear_errors_numpy__mutmut_78": "s is +-1: e / s is e * s",
        "x_nonlinear_errors_numpy__mutmut_87": "einsum's letters renamed: the same contraction",
        "x_nonlinear_errors_numpy__mutmut_95": "the corners are symmetric: theta0 - e s runs over the same 16 "
        "corners, and the maxima are over all of them",
        **{
            f"x_nonlinear_errors_numpy__mutmut_{k}": "only Newton's start changes (the nominal pose, or the "
            "other side of it, micrometres away): the same corner poses"
            for k in (96, 102)
        },
        "x_nonlinear_errors_numpy__mutmut_98": "an unsolved pose's start: None is NaN after the float conversion, "
        "and that pose fails either way",
        **{
            f"x_nonlinear_errors_numpy__mutmut_{k}": "an error exactly at LINEAR_TOL: the tolerance's edge"
            for k in (191, 195)
        },
    },
    # collision.py as at 8628221 (its survivors run again at a148c11)
    "collision": {
        "x__dot__mutmut_8": "einsum's letters renamed: the same contraction",
        # (56-58: the distances the same to the threshold's own tolerance, not to the bit)
        **{
            f"x_segment_distance__mutmut_{k}": "which nearly parallel pairs (an angle under 1e-6 rad: a e - b^2 <= "
            f"PARALLEL_EPS a e) take the parallel branch ({what}): both branches give the closest distance there "
            "to within the lines' spread along the segment, 1e-6 of its length (1 um a metre; the parallel branch "
            "takes s = 0, the general one divides by the rounding in a e - b^2 and its clamping brings s back), "
            "far below any capsule's radius; the verdicts on every test's pairs are the same"
            for k, what in (
                (56, "a pair at the threshold to the last bit"),
                (57, "the threshold / e^2"),
                (58, "the threshold / a^2"),
            )
        },
        **{
            f"x_{f}__mutmut_{k}": "the ends are float arrays already (from the kernels' callers and the tests): "
            "the same floats; np.finfo(None) is float64's"
            for f, k in (
                ("segment_distance", 3),
                ("segment_distance", 5),
                ("segment_distance", 33),
                ("paper_collides", 5),
                ("paper_collides", 7),
                ("conveyor_collision", 47),
                ("conveyor_collision", 49),
            )
        },
        **{
            f"x_{f}__mutmut_{k}": ERRSTATE
            for f, k in [("segment_distance", k) for k in (41, 42, 43, 44)]
            + [("paper_collides", k) for k in (43, 44, 45, 46)]
            + [("_clip_to_region", k) for k in (22, 23, 24, 25, 26, 27)]
            + [("_point_segment_distance_2d", k) for k in (8, 9, 10, 11)]
        },
        **{
            f"x_{f}__mutmut_{k}": "a squared length exactly equal to the smallest normal float (a segment "
            "1.5e-154 mm long): a point either way"
            for f, k in [("segment_distance", k) for k in (35, 36)]
        },
        "x_segment_distance__mutmut_71": "the start s of an exactly parallel pair: every s in [0, 1] leads, "
        "through the clamping of t and the s recomputed from it, to a closest pair",
        **{
            f"x_segment_distance__mutmut_{k}": "t exactly 0 or 1: the s recomputed for it is the s it had (the "
            "closest point of segment 1 to that end)"
            for k in (83, 101)
        },
        **{
            f"x_segment_distance__mutmut_{k}": "a zero-length segment's parameter: its point is the same at any "
            "parameter (d = 0), and the other's is the general formula's f / e where the first is a point"
            for k in (129, 147, 159, 175)
        },
        "x_link_pairs__mutmut_1": "a default no caller uses (link_collision passes the number of links)",
        **{
            f"x_link_collision__mutmut_{k}": "the default method's spelling: every name but the two paper "
            "methods' is the exact test"
            for k in (1, 2)
        },
        "x_link_collision__mutmut_20": "two more radii than links: the extra ones are never read",
        "x__clip_to_region__mutmut_56": "a zero coefficient: -0.0 (a level or vertical segment's -d) gives the "
        "ratio -inf, which max ignores; +0.0 (a vertical segment's d_y) meets the region only with an end inside "
        "it, whose distance is 0 all the same",
        **{
            f"x__clip_to_region__mutmut_{k}": "a segment only touching the region (on its boundary, through a "
            "corner, or ending on it) has an end or a corner at distance 0: the answer is 0 all the same; any "
            "negative t_hi is empty"
            for k in (72, 75, 76)
        },
        "x__point_segment_distance_2d__mutmut_39": "a zero-length segment: p + 0 t is p at any t",
        "x_conveyor_collision__mutmut_70": "the belt is infinite along x: the tool moved a millimetre along x "
        "is as far from it",
    },
    # classify.py as at 1c76ada
    "classify": {
        **{
            f"x_classify_numpy__mutmut_{k}": "what stands in for an unreachable pose's elbows, points and angles: "
            "every mask is and-ed with reach"
            for k in (34, 44, 54)
        },
        **{f"x_classify_numpy__mutmut_{k}": ERRSTATE for k in (55, 56, 57, 58)},
    },
    # reports/optimize.py as at 351b500 (its source unchanged since)
    "optimize": {
        **{
            f"x{f}__mutmut_{k}": "where the designs are evaluated and drawn (workers, client, pool, the scheduler "
            "asked for): the same files, as test_optimize.py's one process, two processes and a Dask cluster show"
            for f, k in [("__run", k) for k in (36, 37, 38, 39, 43, 44, 45)]
            + [("_run_optimization", k) for k in (7, 11, 12)]
            + [("__write", 130)]
        },
        **{
            f"x__run__mutmut_{k}": "flush: sys.stderr is line-buffered (Python 3.9 on), and each progress line ends "
            "with a newline: the same output at the same moments"
            for k in (4, 7, 8)
        },
    },
    # sensitivity/_validate.py as at 3c8511f
    "_validate": {
        "x_block_scaling__mutmut_10": "einsum's letters renamed: the same contraction",
        **{f"x_{f}__mutmut_{k}": ERRSTATE for f, k in [("block_scaling", k) for k in (26, 27, 28, 29)]},
        "x_nan_and_rank__mutmut_23": ERRSTATE,
        **{
            f"x_nan_and_rank__mutmut_{k}": f"a {what} no longer than ZERO_COLUMN times the longest is zero: divided "
            "by 2 instead of 1 it stays zero"
            for k, what in ((60, "row"), (92, "column"))
        },
        "x_nan_and_rank__mutmut_71": "a column exactly ZERO_COLUMN times its pose's longest, to the bit: no K lands "
        "there after the rows are made unit (the rows' twin, 39, is killed by diag(1, 1e-13), whose norms are exact)",
        "x_nan_and_rank__mutmut_153": "an rcond exactly RCOND_MIN, to the bit: the bar's one value, which no "
        "equilibrated K meets (just above and just below are tested)",
        "x_nan_and_rank__mutmut_136": "compute_uv=None reads as false: the singular values alone, the same",
        "x_power_scaled__mutmut_7": "nan_to_num's default nan is 0.0 (and K holds no inf: as_jacobians refuses it)",
        **{
            f"x_power_scaled__mutmut_{k}": "a zero K's power, from frexp of 0 or of 2, is set to 0 on the next line"
            for k in (21, 23)
        },
        "x_real_array__mutmut_3": "np.asarray of an ndarray is that ndarray: the same array either way",
        "x_real_array__mutmut_15": "a dtype's kind is one letter, and 'X' is none: the same test",
    },
    # sensitivity/vertices.py as at 92e1586
    "vertices": {
        "x__vertices__mutmut_7": (
            "np.linalg.inv sets its own error state (numpy.linalg's errstate) inside: the one outside changes nothing"
        ),
        **{
            f"x_{f}__mutmut_{k}": "einsum's letters renamed: the same contraction"
            for f, k in (("_vertices", 20), ("_vertices", 81), ("_vertices", 90), ("vertex_sigmas", 61))
        },
        "x__vertices__mutmut_31": (
            "count >= MAX_CANDIDATES differs only at exactly 200,000 candidates, which only m = 200,000 rows, n = 1 "
            "give (C(m, n) 2^(n-1) = 200,000 has no other solution), whose K x (m x 200,000 entries, 300 GiB) no "
            "machine holds"
        ),
        "x__vertices__mutmut_95": (
            "< for <= at exactly 1 + FEASIBILITY_TOL: the tolerance's one boundary value, which no candidate meets"
        ),
        "x_vertex_sigmas__mutmut_7": "numpy reads any negative size as the one unknown dimension",
        **{f"x_vertex_sigmas__mutmut_{k}": "C(n, n) = 1: a square K's count is the same either way" for k in (22, 27)},
        "x_vertex_sigmas__mutmut_28": (
            "a square K's block half as large (the number of poses a block holds, for memory): each pose's vertices "
            "are its own, so any block gives the same values"
        ),
        **{
            f"x_vertex_sigmas__mutmut_{k}": "max over axis +1 of a 2-D array (poses, candidates) is over axis -1"
            for k in (63, 79)
        },
    },
    # sensitivity/closed.py as at 7e9b20a
    "closed": {
        **{
            f"x_closed_kernel__mutmut_{k}": "the column factors (np.ones(n)) serve only the kernel's kappa, which "
            f"closed_kernel does not ask for ({what}): the same sigmas"
            for k, what in ((2, "shape[+1]"), (3, "shape[-2], equal for the square K it takes"), (8, "None"))
        },
        **{
            f"x_closed_kernel__mutmut_{k}": "do_kappa: the kernel also computes kappa, which closed_kernel does "
            "not return (None reads as false): the same sigmas"
            for k in (10, 16, 19)
        },
        **{
            f"x_closed_numpy__mutmut_{k}": "full_matrices: only U grows (m x m), and U is discarded; s and V^T "
            "are the same"
            for k in (31, 33, 34)
        },
    },
    # limits.py as at e30207a
    "limits": {
        # (the clips, 21-48, were called equivalent here, as the only caller reads no limit at a serial singularity;
        # limit_angles is public, and test_classify_paths.py now checks its angles where the rounding happens)
        **{f"x_limit_angles__mutmut_{k}": "einsum's letters renamed: the same contraction" for k in (16, 45)},
        "x_within_limits__mutmut_9": ERRSTATE,
    },
    # folder.py as at 1f59c38
    "folder": {
        **{
            f"xǁOutputFolderǁ__init____mutmut_{k}": "set again by open() before anything reads it (close() reads "
            "nothing but the lock unless open() took it)"
            for k in (11, 12, 14, 15, 16, 19)
        },
        "xǁOutputFolderǁ__init____mutmut_18": "stamps None instead of {} for a folder without a manifest: the "
        "internal manifest then says null (its only difference), which is read back as no stamps, as {} is",
        "xǁOutputFolderǁopen__mutmut_31": "the lock file truncated to one byte, then written from its start with "
        "more than one: the same file",
        **{
            f"xǁOutputFolderǁ_acquire__mutmut_{k}": "the internal lock file's permission bits (its only "
            "difference): it is removed when the run ends, and deltasens never reads them"
            for k in (10, 12)
        },
        "xǁOutputFolderǁ_acquire__mutmut_35": "None for False where the lock file vanished: falsy, the same retry",
        **{
            f"xǁOutputFolderǁ_check_contents__mutmut_{k}": "stamps missing from a manifest: None fails the "
            "isinstance check and gives no stamps, as {} does"
            for k in (52, 54)
        },
        **{
            f"xǁOutputFolderǁ{f}__mutmut_{k}": "rmtree's ignore_errors on folders of our own, under our lock: "
            "nothing fails to be removed, so the flag changes nothing"
            for f, k in [
                ("install", 52),
                ("install", 54),
                ("install", 55),
                ("remove_saved_runs", 14),
                ("remove_saved_runs", 16),
                ("remove_saved_runs", 17),
                ("close", 5),
                ("close", 7),
                ("close", 8),
            ]
        },
        "xǁOutputFolderǁclose__mutmut_26": "the lock forgotten as '' instead of None: the code never calls close() "
        "twice (only a caller doing so could tell)",
        "x_write_file__mutmut_12": "the words of an OSError without strerror: every fault of a write (a full "
        "disk, a permission, a vanished folder) has them",
        **{f"x__stamp__mutmut_{k}": "the block size the file is read in: the same digest" for k in (13, 15, 16)},
        "x__holder__mutmut_2": 'None or the default is the default, as "" or it is',
        **{
            f"x__write_json__mutmut_{k}": "the temporary file's name, or the internal manifest's layout (its only "
            "difference: indent, key order): json reads the same document"
            for k in (4, 5, 8, 9, 11, 12, 13, 14)
        },
    },
    "cylinder_capability": {
        **{
            f"x_least_capability__mutmut_{k}": "robot_capability reads whole-number poses as the same floats"
            for k in (11, 13)
        },
        "x_least_capability__mutmut_15": "numpy reads a negative size as the unknown one: reshape(-2, 4) is (-1, 4)",
        **{
            f"x_spaced_rotations__mutmut_{k}": "whole-number angles give the same rotations (linspace's are floats)"
            for k in (4, 6)
        },
    },
    "seeded": {
        **{
            f"xǁ_Searchǁ__init____mutmut_{k}": "every caller's samples are floats (a task's alpha_deg): float64"
            for k in (4, 6)
        },
        **{
            f"x__levels__mutmut_{k}": "every caller's samples are floats (a task's alpha_deg): the same float64"
            for k in (4, 6)
        },
        **{f"xǁ_Searchǁ__init____mutmut_{k}": "np.full of the int -1 is int64 already" for k in (34, 37)},
        "xǁ_Searchǁ_evaluate__mutmut_38": "one piece concatenated is the same arrays (a copy)",
        "xǁ_Searchǁ_evaluate__mutmut_40": "every piece's results have the same keys",
        "xǁ_Searchǁ_evaluate__mutmut_41": "the same as _38",
        "xǁ_Searchǁflood__mutmut_11": "the six offsets are their own negatives: the same neighbours",
        "xǁ_Searchǁflood__mutmut_13": "numpy reads a negative reshape size as the rest of the array, as -1",
        "xǁ_Searchǁflood__mutmut_37": "in_turn=None is falsy, as False: the same screen",
        "xǁ_Searchǁcheck__mutmut_2": (
            "level 0 folded in sorted order, not the task's: the fold's worst error (a maximum) and usable (an and) "
            "do not depend on order, and a point's sum of a few float32 errors in float64 is exact in any order"
        ),
        "xǁ_Searchǁcheck__mutmut_21": (
            "the level of a point that failed: it is out of the superset for good, and only the points of candidates "
            "(inside it) are read by level"
        ),
        "xǁ_Searchǁcheck__mutmut_29": "None stored in a bool array is False",
        **{
            f"xǁ_Candidatesǁ__init____mutmut_{k}": (
                "a smaller least height only prunes fewer layer ranges, and fits() drops the ranges too short: the "
                "same ranges kept"
            )
            for k in (15, 16, 23)
        },
        **{
            f"xǁ_Candidatesǁremove__mutmut_{k}": (
                "a removed point counted inside a range's disc that is not makes the range's disc be found again: "
                "the same disc (the set shrank only outside it, and the first centre of the largest is kept)"
            )
            for k in (6, 11, 12, 13)
        },
        "xǁ_Candidatesǁremove__mutmut_31": (
            "the disc of an empty layer has radius2 -1, which fits() refuses (a NaN width, with a RuntimeWarning "
            "from sqrt): the range is dropped as with None"
        ),
        "xǁ_Candidatesǁbest__mutmut_5": (
            "every disc kept fits the question already (__init__ and remove keep no other): best_candidate's check "
            "with other sizes keeps them all, and its order (volume_key) does not depend on the step"
        ),
        "xǁ_Candidatesǁbest__mutmut_6": "the same as _5, with no sizes",
        "x__best_verified__mutmut_10": "None is falsy, as False",
        **{
            f"x__best_verified__mutmut_{k}": (
                "the levels below the lowest of the candidate's points select no point (none is at level j - 1): "
                "the same checks"
            )
            for k in (14, 16)
        },
        "x_seeded_cylinder__mutmut_35": (
            "meshgrid's xy indexing swaps two axes of all three arrays: the same lattice points in another order, "
            "folded in by index"
        ),
        "x_seeded_cylinder__mutmut_90": "with one sample only level 0 is checked, which reads no levels",
        **{
            f"x_seeded_cylinder__mutmut_{k}": (
                "the first halving at most 2 deg apart is at most the 8th (samples in [-180, 180]: 360 / 2^8 < 2), "
                "before either end of the range"
            )
            for k in (105, 106)
        },
    },
    "grown": {
        **{
            f"x_swept__mutmut_{k}": (
                "cylinder_of finds the same candidates itself (largest_cylinders of the same set, at the same layer): "
                "they are passed only to be found once"
            )
            for k in (214, 222)
        },
        **{
            f"x_{f}__mutmut_{k}": "a task's alpha_deg are floats (the task file makes them so): float64"
            for f in ("grown", "swept")
            for k in (3, 5)
        },
    },
    # workspace/filters/plates.py as at 52debb4 (its source unchanged since 334cec9)
    "plates": {
        **{
            f"x_{f}__mutmut_{k}": (
                "whole-number points give the same floats: every operation on them (a difference, a product with "
                "a float parameter, hypot) promotes them to float64"
            )
            for f in ("cylinder_distance", "segment_cylinder_distance")
            for k in (3, 5, 7, 9)
        },
        "x_segment_cylinder_distance__mutmut_58": (
            "<= for < on a tie fa = fb: a convex function's minimum then lies in [a, b], inside either bracket kept"
        ),
        **{f"x_beyond__mutmut_{k}": ERRSTATE for k in (13, 14, 15, 16)},
        "x_beyond__mutmut_28": (
            "a segment exactly `length` long: p + d (length / n) is q up to one rounding (p + (q - p)), 1e-13 mm, "
            "where the reference takes q itself"
        ),
        **{
            f"x_rises_into__mutmut_{k}": "its callers pass float arrays (the shoulders and elbows): the same floats"
            for k in (3, 5, 7, 9)
        },
        "x_rises_into__mutmut_39": "t1 of a segment that does not rise is never read: the answer is `up & ...`",
        "x_rises_into__mutmut_73": (
            "a segment with no horizontal extent (dd = 0) has the same point at t = 0 and t = 1 seen from above: "
            "rho2 is the same"
        ),
        **{
            f"x_body_collision__mutmut_{k}": "its callers pass float poses (full_poses): the same floats"
            for k in (11, 13)
        },
        "x_body_collision__mutmut_25": (
            "the plate's centre with a third coordinate: cylinder_distance reads x and y only"
        ),
        **{
            f"x_body_collision__mutmut_{k}": (
                "< as <= for a link exactly at its radius plus the clearance from a plate or the tool: touching, "
                "the one distance no pose meets (a golden section's or a segment distance's minimum is not a round "
                "number)"
            )
            for k in (55, 67, 93, 109, 146, 164)
        },
        **{
            f"x_body_collision__mutmut_{k}": (
                "<= for < where the plates are exactly the clearance apart (or exactly touching): the one gap no "
                "pose meets"
            )
            for k in (202, 206, 208)
        },
        "x_body_collision__mutmut_162": "the base plate's centre is (0, 0) for every chain: chain 1's is chain 0's",
        "x_body_collision__mutmut_122": (
            "the base plate's centre with a third coordinate: cylinder_distance reads x and y only"
        ),
    },
    # sensitivity/capability.py as at e2fb330
    "capability": {
        "x__bounds__mutmut_7": "real_array's default error is SensitivityError: the same exception and words",
        "x__bounds__mutmut_26": "real_array returns float64: asarray(dtype=None) keeps it",
        "x__bounds__mutmut_28": "the same as _26",
        "x_capability__mutmut_49": "numpy reads any negative size of reshape as the one unknown: -2 as -1",
        "x__inverse__mutmut_10": (
            "J is read only at the poses neither NaN nor singular: at those the identity nan_and_rank puts in "
            "their place is inverted and never read (a NaN pose's figures are NaN, a singular one's forces 0 or "
            "the statics' LPs)"
        ),
        **{
            f"x_{f}__mutmut_{k}": "max, sum or all over axis +1 of a 2-D array is over -1: the same"
            for f, ks in (
                ("closed_numpy", (16, 49)),
                ("_convex", (54, 118)),
                ("_ball_maxima", (80,)),
                ("_axis_lps", (45, 60, 81, 101)),
                ("_statics_lps", (32, 117, 127, 146, 160, 198)),
            )
            for k in ks
        },
        "x_closed_numpy__mutmut_36": (
            "errstate of the forces' divisions, which divide by a row of J's largest entry: never 0 for a J "
            "inverted (a singular pose's is NaN): no warning to suppress"
        ),
        **{
            f"x__convex__mutmut_{k}": (
                "the statics' scale without J: the fallback scale sets only the solver's units (each block "
                "certified on its own at either); the answers the same within CERT_TOL, as the tests with and "
                "without J show"
            )
            for k in (78, 82)
        },
        "x__convex__mutmut_124": "None stored into a float array is NaN: the same",
        "x__held_at_singularities__mutmut_23": "the same as x__convex__mutmut_124",
        "x__held_at_singularities__mutmut_5": (
            "a redundant K's force is NaN (it has no single J), never 0: no pose is picked either way"
        ),
        **{
            f"x__held_at_singularities__mutmut_{k}": "an empty index array of floats is never used (len 0)"
            for k in (11, 13)
        },
        "x__ball_maxima__mutmut_20": "a zero row's value is 0 at any scale: 0 x 2 is 0",
        "x__ball_maxima__mutmut_44": "einsum's letters in upper case: the same contraction",
        **{
            f"x_{f}__mutmut_{k}": (
                "< for <= at the certificate's tolerance exactly (a relative error of exactly 1e-8): the one value "
                "no solver's residual meets"
            )
            for f, ks in (("_ball_maxima", (74, 79)), ("_axis_lps", (93, 99)), ("_statics_lps", (172, 178)))
            for k in ks
        },
        **{
            f"x__axis_lps__mutmut_{k}": (
                "a float mask: passed[bounded] = bool stores 1.0 and 0.0, and .all() reads them as the booleans"
            )
            for k in (17, 19)
        },
        "x__axis_lps__mutmut_77": (
            "g = 0 with >=: sum(mu) / 0 is inf (or NaN for 0 / 0, ignored), and inf or NaN fails the certificate "
            "as the np.inf of > does"
        ),
        **{
            f"x__statics_lps__mutmut_{k}": (
                "the statics' scale (a guess from J, or its fallback): it sets only the solver's units, each block "
                "certified on its own at any; the answers the same within CERT_TOL"
            )
            for k in (28, 40, 45, 46, 48, 50, 56, 58, 59, 69)
        },
        "x__statics_lps__mutmut_35": (
            "errstate of 1 / the largest |J_ji|: never 0 for a J inverted, and NaN for a singular pose's (no "
            "warning): no warning to suppress"
        ),
        **{
            f"x__statics_lps__mutmut_{k}": (
                "each equality divided by another positive number (or a zero equation by 2): the same solution set, "
                "certified in the scaled rows"
            )
            for k in (80, 81, 92)
        },
        **{f"x__statics_lps__mutmut_{k}": "einsum's letters in upper case: the same contraction" for k in (115, 159)},
        "x__statics_lps__mutmut_186": (
            "<= for < at exactly CERT_TOL: the one value (1e-8 of the scale, exactly) no solver's s meets"
        ),
    },
}
