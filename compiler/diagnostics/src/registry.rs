//! The registry of diagnostic codes: one place that lists every code, its title and its
//! explanation. `robotc explain CODE` prints an entry; docs/diagnostics.md is generated
//! from this table and `fix_examples.rs` (`docs::markdown`, compared with the page by a test),
//! and another test checks every code is produced somewhere.

use serde::Serialize;

/// A stable diagnostic code such as `E0201`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct Code(pub &'static str);

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// What a code means, why it exists, and how to fix what it reports.
#[derive(Debug)]
pub struct CodeInfo {
    pub code: Code,
    pub title: &'static str,
    pub explanation: &'static str,
}

macro_rules! codes {
    ($( $konst:ident = $code:literal, $title:literal, $expl:literal; )*) => {
        $( pub const $konst: Code = Code($code); )*
        /// Every code robotc can emit, in code order.
        pub static CODES: &[CodeInfo] = &[
            $( CodeInfo { code: $konst, title: $title, explanation: $expl }, )*
        ];
    };
}

codes! {
    INVALID_UTF8 = "E0001", "source is not valid UTF-8",
        "A source file must be UTF-8 text. The bytes at the reported position are not; they \
         were replaced so the rest of the file could still be checked. Save the file as UTF-8.";
    UNKNOWN_CHARACTER = "E0002", "character not allowed here",
        "The lexer met a character that starts no token of the language (for example a NUL \
         byte, `$` or `?`). Remove it, or put it inside a string.";
    UNTERMINATED_STRING = "E0003", "unterminated string",
        "A string literal opened with `\"` has no closing quote on the same line. Strings \
         cannot span lines; close it before the end of the line.";
    UNTERMINATED_COMMENT = "E0004", "unterminated block comment",
        "A `/*` comment is never closed with `*/`. Everything after it would be ignored, so \
         the compiler reports it instead.";
    INVALID_NUMBER = "E0005", "number out of range",
        "A numeric literal is too large to be represented as a finite 64-bit float, or an \
         integer count does not fit. Robot programs never need such values; check the digits.";
    TOO_DEEP = "E0006", "nesting too deep",
        "Brackets, parentheses or braces are nested deeper than the compiler accepts (64 \
         levels). No real program needs this; it usually means brackets are not closed.";
    UNKNOWN_ESCAPE = "E0007", "unknown escape in a string",
        "A backslash in a string starts an escape, and the language has these: `\\\"` (a \
         quote), `\\\\` (a backslash), `\\n` (a new line) and `\\t` (a tab). Any other \
         character after a backslash is an error rather than a silent guess; write `\\\\` \
         for a backslash itself.";
    MORE_DIAGNOSTICS = "E0008", "more diagnostics than are shown",
        "Every output shows at most 100 diagnostics per file (the first ones, in order), \
         then this one line with the number left out, so a damaged or generated file \
         cannot flood a terminal, a log or an editor. The exit code counts them all. \
         `--all-diagnostics` shows every one. Usually the first errors are the cause of \
         the rest: fix them and check again.";
    UNEXPECTED_TOKEN = "E0101", "unexpected token",
        "The parser found a token where the grammar does not allow it. The message lists \
         what would have been accepted. The parser recovers at the next line or block, so \
         later errors are still reported.";
    UNEXPECTED_EOF = "E0102", "unexpected end of file",
        "The file ends in the middle of a construct, typically a block whose `}` is missing.";
    UNKNOWN_NAME = "E0201", "unknown name",
        "A name is used that no declaration introduces: an object, slot, region, parameter \
         or loop variable. The help line suggests the closest existing name.";
    DUPLICATE = "E0202", "duplicate definition",
        "Two declarations of the same kind of thing use one name in one scope (two objects, \
         two slots of one object, two skills, two parameters). Rename one of them.";
    UNKNOWN_KIND = "E0203", "unknown kind",
        "An object or kind declares a kind that does not exist. Kinds are the five \
         categories (part, tool, machine, bench, misc), the built-in `human`, or a `kind` \
         declared in the program.";
    UNKNOWN_ROBOT = "E0204", "unknown robot model",
        "A robot is declared with a model that robotc does not ship and that no `urdf` \
         property points to. `robotc robots` lists the shipped models.";
    UNKNOWN_TOOL = "E0205", "unknown tool model",
        "A tool is declared with a model that robotc does not ship. Give its properties \
         (tcp, mass) yourself with the model `custom`, or use a shipped tool.";
    UNKNOWN_SLOT = "E0206", "unknown slot",
        "`object.slot` names a slot the object (or its kind) does not declare.";
    FRAME_CYCLE = "E0207", "cycle in the frame tree",
        "Every object's pose is relative to a parent; following the parents must end at the \
         cell. Here an object is (indirectly) placed in or on itself.";
    UNKNOWN_FILE = "E0208", "cannot use file",
        "A `use \"file.robo\"` names a file that cannot be read, or a `use std.x` names a \
         stdlib module that does not exist.";
    UNKNOWN_PREDICATE = "E0210", "unknown condition",
        "A `requires`/`ensures` condition names a predicate that is neither built in \
         (holding, hand_empty, clear, free, in, on, at, fastened, aligned, handed, \
         stackable) nor declared with `fact`.";
    UNKNOWN_SKILL = "E0211", "unknown skill",
        "A statement calls a skill (or task) that does not exist. Standard skills come from \
         the stdlib; your own are declared with `skill`.";
    UNKNOWN_PROPERTY = "E0212", "unknown property",
        "A property inside a cell, kind, object, robot, tool, region or grasp block is not \
         one the compiler knows. The help line suggests the closest one.";
    CELL_COUNT = "E0213", "not exactly one cell",
        "A program describes one work cell. Tasks refer to its objects, so a program with \
         tasks needs exactly one `cell`.";
    RESERVED_NAME = "E0214", "reserved name",
        "A skill, task, object or parameter uses a name reserved for a motion primitive or a \
         category (approach, linear, joint, open, close, attach, detach, guarded, wait, \
         rotate, retract, part, tool, …). Choose another name.";
    WRONG_DIMENSION = "E0301", "wrong unit dimension",
        "A quantity has the wrong physical dimension: a length where a mass is expected, an \
         angle where a length is expected, and so on. Units are part of the language; use a \
         unit of the expected dimension.";
    UNKNOWN_UNIT = "E0302", "unknown unit",
        "The word after a number is not a unit robotc knows. Known units: mm, cm, m, deg, \
         rad, g, kg, N, Nm, s, ms, mm/s, m/s, deg/s, rad/s.";
    MISSING_UNIT = "E0303", "missing unit",
        "A physical quantity is written as a bare number. robotc never guesses units: write \
         `40 mm`, not `40`.";
    WRONG_SHAPE = "E0304", "wrong value shape",
        "A property expects a vector of a given length (`[x, y, z] mm`) or a single value, \
         and got something else.";
    WRONG_ARG_KIND = "E0305", "argument of the wrong kind",
        "A skill parameter is declared with a kind (part, slot, location, length, …) and \
         the argument given is not of that kind, for example a slot where a part is \
         expected.";
    WRONG_ARITY = "E0306", "wrong number of arguments",
        "A skill is called with more or fewer arguments than it declares.";
    OUT_OF_RANGE = "E0307", "value out of range",
        "A value is physically meaningless: a negative mass or size, a zero grid pitch, a \
         grid with no rows.";
    WRONG_PREPOSITION = "E0308", "wrong preposition",
        "A skill parameter declares the word that introduces it (`stack X on Y`), and the \
         call uses a different word there.";
    MISSING_SIZE = "E0309", "an object without a size",
        "Every part, tool, bench and machine of a cell has a size (`size [x, y, z] mm`, from \
         its kind or its own block): robotc checks what it rests on, what it may touch and \
         whether the gripper can close on it by its true shape, and an object without one \
         has none to check. A `misc` object may go without one: it is then a bare frame \
         (a palette's pattern of slots) that takes no space. \
         The built-in `human` needs no size either. Give the kind, or the object, a size.";
    CATEGORY_FORBIDS = "E0401", "the object's category forbids this",
        "Categories limit what may be done to an object: only parts and tools can be \
         picked, a bench or a machine cannot be moved, a machine cannot be stacked on. The \
         rule comes from the object's kind.";
    NOT_STACKABLE = "E0402", "not stackable",
        "Something is stacked on an object whose kind does not declare a `top` slot or is \
         not marked `stackable`.";
    ONTO_ITSELF = "E0403", "an object put on itself",
        "A call would set an object down on itself, into a slot of its own, or onto \
         something that stands on it (`stack block1 on block1`, `place tray at tray.A1`). \
         Nothing can carry itself: put it into a free slot or onto another object.";
    GRASP_OUTSIDE_STROKE = "E0410", "grasp width outside the tool's stroke",
        "A parallel gripper closes its jaws along the TCP frame's y axis, and its model \
         declares the range its jaws cover (`stroke`: the Robotiq Hand-E 0 to 50 mm). The \
         object's width across the jaws at the grasp it is picked by (the grasp's `width`, \
         else the object's shape measured along that axis) must lie inside it, else the \
         jaws cannot open wide enough or cannot close on it. A tool that declares no stroke \
         cannot be shown to hold anything and is refused the same way.";
    GRIP_TOO_WEAK = "E0411", "grip too weak for the object's weight",
        "A gripper holds by friction: its two jaws press with the grip force its model \
         declares (`grip`), and each jaw holds the friction coefficient times that force \
         (0.3 unless the tool says `friction`). When the object's weight (mass times \
         9.80665 m/s²) is more than the two jaws hold, the part would slip out. The message \
         says by how much; use a stronger gripper, jaw pads of a higher friction or a \
         lighter part.";
    NO_SPINDLE = "E0412", "the tool cannot turn",
        "`rotate` turns the tool about its axis (a screwdriver's or nutrunner's spindle). \
         The cell's tool model has no spindle, so the motion cannot be made. Use a tool \
         with one, or declare `spindle` in a custom tool that has one.";
    NO_FORCE_SENSING = "E0413", "the robot cannot sense forces",
        "A force-guarded move (`guarded linear to ... until F`) and a force wait (`wait \
         force F`) stop on a measured contact force. The robot model has no force sensing \
         (the ABB IRB 140 needs the Force Control option and an external sensor, which \
         robotc does not drive), so the step could never stop where it should. Use a robot \
         that senses forces (UR e-Series, KUKA LBR iiwa) or a skill without such moves.";
    REQUIRES_FAILED = "E0501", "a skill's precondition does not hold",
        "Each skill states what must hold before it runs (`requires`). The compiler follows \
         the world state from the cell's initial layout through every statement; at this \
         call the condition is false. The notes say what the state is and which earlier \
         statement made it so.";
    LOOP_MISMATCH = "E0502", "loop lists of different lengths",
        "A `for a, b in LIST1, LIST2` loop walks both lists together, so they must be \
         equally long.";
    NO_CANDIDATE = "E0503", "no candidate for `any`",
        "`any KIND` lets the compiler choose an object of that kind, but no object of the \
         kind satisfies the skill's conditions at that point of the program.";
    RECURSION = "E0504", "recursive skill or task",
        "A skill or task calls itself, directly or through others. Programs are expanded \
         into a finite sequence of motions, so recursion is not allowed.";
    BAD_RANGE = "E0505", "invalid name range",
        "A range `block1..block9` must join two names with the same stem and numeric \
         suffixes in increasing order.";
    REACTION = "E0507", "invalid failure reaction",
        "`on failure PRIMITIVE` in a skill body names what the robot does when the skill \
         fails at run time (a condition that does not hold, a jam, a timeout): motions that \
         make sense from wherever the robot stopped — retract, open, close, rotate, wait, \
         detach. A reaction cannot move to a target (its pose is not known in advance), \
         and `on` introduces nothing else in a skill body.";
    ENSURES_INVALID = "E0506", "condition cannot be ensured",
        "An `ensures` names a derived condition (clear, free, hand_empty, stackable) that \
         follows from the world and cannot be made true directly; ensure the relation that \
         implies it instead.";
    OUT_OF_REACH = "E0701", "target out of reach",
        "A pose the robot must reach (an approach, grasp, place or handover point) lies \
         farther from the robot than its arm can stretch, or closer than it can fold. The \
         message gives the distance and the reach; move the object or the robot.";
    JOINT_LIMIT = "E0702", "target needs a joint beyond its limit",
        "Every inverse-kinematics solution of the target needs at least one joint outside \
         its range. The message names the joint, the angle it would need and its limits. \
         Rotate the object or choose another grasp.";
    NO_IK_SOLUTION = "E0703", "no joint solution found",
        "The numeric inverse-kinematics solver did not find a solution (for redundant arms \
         such as the iiwa). This is not a proof of unreachability: move the target closer \
         to the middle of the workspace, or give another grasp.";
    PATH_BLOCKED = "E0704", "the path cannot be followed",
        "A straight-line move would pass a singularity, change the arm's configuration \
         (for example flip the elbow) or make a joint jump. The message says where along \
         the move. Add an intermediate joint move, or change the approach.";
    COLLISION = "E0705", "collision",
        "Along a move, a robot link, the tool or the held object would hit an object of the \
         cell or the robot itself. The message names both and says where along the move.";
    PAYLOAD = "E0706", "payload exceeded",
        "The tool's mass plus the held object's mass exceed the robot's rated payload.";
    NO_PLACEMENT = "E0707", "no reachable placement in the region",
        "A place target given as a goal region was sampled (positions in the box and the \
         free rotations, by priority: those that worked before first, those that failed \
         last), and no sample could be reached and followed through without a collision. \
         The message names the nearest miss (where in the region, and why: out of reach, a \
         joint limit, what hits what), the notes the next ones.";
    NO_ROBOT = "E0708", "no robot to verify with",
        "Tasks are verified geometrically for the cell's robot; the cell has none, or more \
         than one (choose one with `--robot`), or its model could not be loaded.";
    NO_EXECUTABLE_CANDIDATE = "E0709", "no candidate for `any` can be executed",
        "`any KIND` lets the compiler choose the object. Every object of the kind whose \
         conditions hold at that point was tried, those that worked before first, and none \
         can be executed by the robot: each is out of reach, needs a joint beyond its \
         limit, or collides on the way. The message says why for the nearest misses; the \
         notes give the order in which the candidates were tried.";
    HOVERING = "E0720", "object hovers above its support",
        "An object that is not `fixed` must rest on something: its bottom face on the top \
         face of the object below it, or on the cell floor (z = 0), within the cell's \
         `tolerance` (0.5 mm unless the cell says otherwise). This one's bottom face is \
         above the highest top face under it; the message says by how much. Positions \
         given with `at` are in the parent's frame, whose origin is the centre of the \
         parent's bottom face: an object on a 20 mm table is `at [x, y, 20] mm`. Declare \
         the object `fixed` if it is mounted (a shelf on a wall). The check is made for the \
         declared cell and for the world after every step.";
    SUNK = "E0721", "object sunk into its support",
        "An object's bottom face lies below the top face of what it stands on (or below \
         the cell floor), deeper than the cell's `tolerance`: the two solids would occupy \
         the same space. The message names both and the depth. Raise the object to the top \
         face of its support (in the support's frame, the top face is at z = its height).";
    UNSUPPORTED = "E0722", "object does not rest on a face",
        "An object that is not `fixed` nor fastened must rest on one of its faces: a box \
         tilted onto an edge or a corner, or a cylinder lying on its round side or standing \
         in a slot whose floor faces sideways, would fall or roll. Turn it upright, fasten \
         it (`initially fastened(bolt, die)`), or declare it `fixed` if it is held in place.";
    OVER_EDGE = "E0723", "object would tip over an edge",
        "An object's centre of mass must lie inside the hull of its contact with what it \
         rests on. This one stands partly over an edge (a block half over a table's edge, \
         a box wider than the top it stands on, off centre); the message says how far \
         outside its centre of mass is. Move it so it stands over its support.";
    UNSTABLE_STACK = "E0724", "stack would tip over",
        "A stack is checked as a whole: the combined centre of mass of an object and of \
         everything resting on it must lie inside the object's contact with its support. \
         Each object here may stand on the one below, but together they tip; the message \
         names the base, what it carries and by how much. Stack straighter, or lower.";
    OVERLAP = "E0725", "objects interpenetrate",
        "Two solids (boxes and cylinders, by their true shapes) occupy the same space deeper \
         than the cell's `tolerance`: two objects declared in one slot, a wall through a \
         block, a part placed into an occupied slot or onto a region's spot where another \
         already stands. The message names both and the depth; for the declared cell it is \
         at the declaration, for a step at the statement after which they overlap. Objects \
         fastened to each other (a screw in its nut) may interpenetrate.";
    REGION_FOOTPRINT = "E0726", "object's footprint does not fit the region",
        "A goal region holds the whole footprint of what is placed in it, not only its \
         origin: every point of the object's outline, seen from above, lies inside the \
         region's box (within the cell's `tolerance`). A region smaller than the object has \
         no place for it. Enlarge the region or place a smaller object.";
    FASTENED = "E0727", "the object is fastened",
        "An object fastened to another (`fastened(bolt, die)`, made by `screw` or declared \
         `initially`) cannot be picked, nor can the object something is fastened to: undo \
         the fastening first (`unscrew bolt`). The message names the fastening and where \
         it was made.";
    FIXED_OBJECT = "E0728", "a fixed object cannot be picked",
        "An object declared `fixed` is mounted where the cell declares it (a shelf on a \
         wall, a fixture bolted to the table): it needs no support, and for the same reason \
         the robot cannot lift it. A step whose skill attaches it to the gripper (`pick`, \
         and every skill that picks) is an error at the statement, with the declaration \
         in a label. If the object is loose, remove `fixed` and let it rest on its support.";
    RESTS_ELSEWHERE = "E0729", "the object rests on another object than the one it is placed on",
        "What an object is declared on or in (`on table`, `in tray.T1`, a region on a \
         bench) is what the symbolic checks believe carries it: `clear(tray)` holds when \
         nothing is on the tray, and picking the tray leaves what is on the table alone. \
         An object whose bottom face rests on the top face of something else (a block \
         declared on the table at the height of a tray lying there) would make them wrong: \
         picking the tray would lift or topple it. Declare it on what carries it, with its \
         position in that object's frame. A `misc` object without a size (a bare frame of \
         slots) carries nothing itself and is exempt.";
    MESH_UNREADABLE = "E0730", "mesh file cannot be read",
        "A mesh named by an object (`mesh \"fixture.stl\"`) or by a URDF link \
         (`<mesh filename=\"…\"/>`) must be a readable file. An object's path is relative \
         to the file that declares it, a URDF's relative to the URDF; check the spelling \
         and where the file lies.";
    MESH_FORMAT = "E0731", "not a mesh format robotc reads",
        "Meshes are read from STL (ASCII or binary, `.stl`) and Wavefront OBJ (`.obj`) \
         files, told apart by the extension. Export the part from CAD as STL or OBJ \
         (COLLADA `.dae` and STEP are not read).";
    MESH_MALFORMED = "E0732", "malformed mesh file",
        "The file has the extension of a mesh format but its content is not that format: a \
         binary STL whose triangle count does not match its length, an ASCII STL with a \
         broken facet, an OBJ face naming a vertex it does not have, or a coordinate that \
         is not a finite number. Export the mesh again; the reason names the first fault.";
    MESH_EMPTY = "E0733", "mesh without triangles",
        "The mesh file holds no triangle with three distinct corners, so it describes no \
         surface: nothing could collide with it or rest on it. A CAD export that selected \
         nothing, or an OBJ with only points or lines, does this.";
    MESH_TOO_LARGE = "E0734", "mesh with more than a million triangles",
        "A mesh is refused above 1 000 000 triangles before its triangles are stored (a \
         binary STL by the count in its header, an OBJ by counting its faces first, an \
         ASCII STL as soon as its count passes the limit), so the check stays fast and \
         bounded in memory. Collision needs far less detail than rendering: decimate the \
         mesh in CAD or a mesh tool.";
    MESH_DEGENERATE = "E0735", "mesh encloses no volume",
        "Every point of the mesh lies in one plane or on one line (a flat sheet, a single \
         triangle), so it has no convex hull with a volume and no inside: as a solid it \
         would be nothing, and an object lying on it or a link passing through it could \
         not be checked. Give the part its thickness in CAD.";
    MESH_NOT_CLOSED = "E0736", "mesh is not a closed surface",
        "`collision exact` uses the triangle mesh itself, and a solid's inside is only \
         defined when the surface is closed and consistently oriented: every edge shared by \
         exactly two triangles, traversed in opposite directions. This mesh has an edge \
         with one triangle (a hole) or with three or more (non-manifold), or two triangles \
         that turn it the same way; a robot link wholly inside it could go unnoticed. \
         Repair the mesh (close its holes, unify its normals), or use `collision hull`, \
         which needs only the points.";
    MESH_PACKAGE = "E0737", "`package://` mesh not found",
        "A URDF names meshes as `package://NAME/PATH`. robotc looks for a folder NAME in \
         each `--package-path DIR` (repeatable; DIR itself or DIR/NAME), in each folder of \
         the `ROS_PACKAGE_PATH` environment variable, and among the folders above the URDF \
         (a URDF in `my_arm/urdf/` finds `package://my_arm/`). None had it: pass the \
         folder that holds the package with `--package-path`.";
    MESH_CLAUSE = "E0738", "malformed `mesh` or `collision` property",
        "An object or kind takes `mesh \"FILE\"` with an optional `unit mm|cm|m` (the \
         file's length unit, metres by default) and `scale S` or `scale [SX, SY, SZ]` \
         (positive factors), and `collision hull|exact` (a convex hull of the mesh, the \
         default, or the triangle mesh itself). A `collision` without a `mesh`, an unknown \
         unit or word, or a scale that is not positive is this error.";
    MESH_OPEN = "E0739", "warning: mesh is not a closed surface",
        "The mesh has an edge with one triangle (a hole), an edge with three or more \
         (non-manifold) or triangles turned against their neighbours. With `collision \
         hull` (the default) the convex hull of its points is still a sound solid, larger \
         than the part, so this is a warning: the export may have lost faces, or be a \
         visual shell rather than the part. `collision exact` refuses such a mesh \
         (E0736).";
    LAYOUT_OVERLAP = "E0750", "the robot overlaps an object of the cell",
        "Every task starts with the robot at its home pose in the declared cell. Its base, \
         or another of its links at the home pose, lies inside an object (a robot placed \
         inside a table, a bench declared over the robot's foot). No motion could start, so \
         this is reported once, at the declarations, instead of a collision at 0 % of every \
         task's first move. Move the robot or the object.";
    ROBOT_UNSUPPORTED = "E0751", "the robot stands on nothing",
        "A robot's base must stand on something the cell declares: the floor (z = 0, the \
         robot upright) or a face of an object (a pedestal's top, a beam's underside, a \
         wall), the robot's z axis pointing out of that face, within the cell's tolerance. \
         A base in mid-air is held by something the cell does not model, and verification \
         would let the arm pass through it. Declare what the robot stands on, or put it on \
         the floor.";
    NO_PATH_PLANNED = "E0760", "no collision-free path found",
        "A joint move (`joint to`, `approach`, the free move between a retract and the \
         next approach) collides on its direct path to every joint solution of its target, \
         so robotc planned a path around the obstacle (RRT-Connect in joint space over the \
         step's collision world, docs/planning.md) and found none within the planning \
         budget. The message says what the direct move hits and after how many samples \
         (and milliseconds) planning gave up; the samples, not the time, bound the search, \
         so the answer is the same on every machine. Move the obstacle or the target, or \
         raise the cell's budget (`planning budget 6000`).";
    SIM_DISAGREES = "E0770", "the simulator stops a verified task",
        "Verification accepted the task, but robotc's own simulator, running it without any \
         injected fault, stops it: at the step the message names, the simulated robot, its \
         tool or its world contradicts what verification proved (a collision, a lost object, \
         a joint limit). robotc's yes must mean the robot can, so `check` and `build` refuse \
         the program instead of emitting code whose behaviour was not shown. This is a defect \
         of robotc, not of the program: please report it with the file. Until it is fixed, \
         change the step (another target, slot or approach) so that both agree; `robotc run` \
         shows what the simulator sees.";
    KIN_UNKNOWN_ROBOT = "E0801", "unknown robot (kin)",
        "`robotc kin` and `robotc robots` were given a robot name that is not a shipped model \
         nor a URDF file. The help line names the closest shipped model.";
    KIN_BAD_NUMBER = "E0802", "not a finite number (kin)",
        "A value of `--joints`, `--pose` or `--seed` is not a finite number.";
    KIN_WRONG_COUNT = "E0803", "wrong number of values (kin)",
        "`--joints` and `--seed` need one value per joint of the robot; `--pose` needs seven \
         values X,Y,Z,QW,QX,QY,QZ (millimetres and a unit quaternion).";
    KIN_BAD_QUATERNION = "E0804", "not a unit quaternion (kin)",
        "The quaternion of `--pose` is too far from unit length to be a rotation; check the \
         order (w first) and the digits.";
    KIN_UNREACHABLE = "E0805", "pose proven unreachable (kin)",
        "`robotc kin ik` proved that no joint configuration reaches the pose: it is beyond \
         the reach, too close, or every branch needs a joint outside its limits.";
    KIN_NO_SOLUTION = "E0806", "no solution found (kin)",
        "The numeric IK solver did not converge. This is not a proof: try `--seed` near the \
         expected configuration.";
    KIN_BAD_MODEL = "E0807", "robot model cannot be loaded (kin)",
        "A URDF file given to `--robot` could not be read or parsed; the message says why.";
    KIN_OUTSIDE_LIMITS = "E0808", "joints outside their limits (kin, warning)",
        "`robotc kin fk` computed the pose of joint values outside the robot's limits. The \
         pose is printed, but no real robot can take that configuration.";
    CAPABILITY = "E0901", "the target cannot express this",
        "A skill uses a motion the chosen target language cannot express faithfully, for \
         example a force-triggered release on a controller without its force option. \
         robotc refuses to emit code that would silently behave differently; choose \
         another target or robot, or change the skill.";
    TARGET_MISMATCH = "E0902", "target language does not match the robot",
        "`--target` names a language the robot's controller does not run (URScript for an \
         ABB robot, say). Leave `--target` out to use the robot's own language, or choose \
         another robot with `--robot`.";
    UNKNOWN_SIGNAL_ROLE = "E0903", "unknown tool signal role",
        "A tool's `signal NAME: do|di N` line names its signal by role, and the role says \
         what the program does with it on every target: `grip`, `close`, `open`, \
         `open_sensor`, `closed_sensor`, `object_detected`, `activate`, `start`, `reverse`, \
         `torque_reached` (docs/targets/io.md). A name outside that list would be a signal \
         no target drives or reads.";
    SIGNAL_DIRECTION = "E0904", "signal declared with the wrong direction",
        "Each role has one direction: outputs (`grip`, `close`, `open`, `activate`, \
         `start`, `reverse`) are declared with `do`, inputs (the sensors, `torque_reached`) \
         with `di`. A role is one bit, so a multi-bit `group` signal serves none.";
    GRIPPER_WIRING = "E0905", "contradictory tool wiring",
        "The tool's signals do not describe one way to drive it: a `grip` valve together \
         with `close`/`open` coils, only one of `close` and `open` (a gripper on one valve \
         declares `grip`), or two roles on the same signal.";
    SIGNAL_NOT_ADDRESSABLE = "E0906", "the target cannot address this signal",
        "The controller the program is built for has no way to reach the signal as \
         declared: URScript reaches digital I/O by number (tool connector 0..1, control box \
         0..7) and URCap functions, RAPID by signal name, Sunrise through IO groups. The \
         message says which signal and why; declare it in the cell's tool block as \
         `signal ROLE: do N`.";
    SCREWING_NOT_COMPLIANT = "E0910", "the target cannot screw with compliance",
        "Screwing runs with the arm compliant along the tool axis (docs/runtime.md, \
         \"Contact\"): it presses the bit into the screw and follows the screw while the \
         spindle turns, so neither the arm nor the thread fights the other. URScript does \
         it with `force_mode`, Sunrise with a `CartesianImpedanceControlMode`; a standard \
         ABB IRB controller has no force or impedance control (SoftMove and Force Control \
         are options robotc does not assume), so RAPID would turn the spindle with the arm \
         held rigid. Screw on a UR or an LBR iiwa cell (`--robot ur5e`), or leave the \
         screwing to a station whose spindle feeds itself.";
    THREAD_PITCH = "E0911", "thread pitch out of range",
        "A screw kind's `pitch` is the distance its thread advances in one turn: while the \
         spindle turns the screw by an angle, the TCP feeds along the tool axis by the pitch \
         times the turns (into the part when tightening, out when loosening). It must be a \
         length above zero and at most 10 mm: ISO metric coarse threads run from 0.35 mm (M2) \
         to 6 mm (M64), and a larger figure is almost always the wrong unit. Give the pitch \
         of the thread per turn (`pitch 1.25 mm` for M8 coarse), or leave it out: a screw \
         without a pitch is turned without a feed.";
    UNKNOWN_RULE = "E0601", "unknown grammar rule",
        "A grammar term `<name>` refers to a rule that no grammar defines.";
    UNKNOWN_MODALITY = "E0602", "unknown modality",
        "An other-modality term `x:modality` names a modality robotc has no parser for. \
         Known: select, point, gesture.";
    GRAMMAR_ACTION = "E0603", "invalid grammar action",
        "A grammar rule's action (after `=>`) calls a skill that does not exist, with the \
         wrong number of arguments, or uses a variable that the rule never binds.";
    SINGLETON_VARIABLE = "W0601", "variable used only once",
        "A grammar variable appears once in its rule: it binds nothing and is passed \
         nowhere. It is usually a typo of another variable.";
    UNREACHABLE_RULE = "W0602", "unreachable grammar rule",
        "A grammar rule is never referred to, directly or through other rules, from the \
         root rule `command` (or, without one, the grammar's first rule). The multimodal \
         parser starts at the root, so no input can ever match it.";
    LEFT_RECURSION = "E0604", "left-recursive grammar rule",
        "A grammar rule can begin with a reference to itself before any word or input is \
         matched (directly, or through rules that may match nothing). An incremental parser \
         would expand it forever, so its alternatives are not used.";
    SPEECH_UNKNOWN_WORD = "E1001", "word not in the recogniser's dictionary",
        "A word of a grammar rule is not in the speech recogniser's pronunciation dictionary \
         (`cmudict-en-us.dict`, or the file given with --dict), cannot be written as \
         dictionary words (`woodenblock` as `wooden block`), and the letter-to-sound step \
         gave it no pronunciation (espeak-ng is missing or failed, `$ROBOTC_SPEECH_LTS` is \
         `none`, or espeak-ng gave a phoneme the acoustic model has no phone for; the note \
         says which). A recogniser cannot hear a word it cannot pronounce, so the grammar \
         is not exported.";
    SPEECH_NO_DICTIONARY = "E1002", "recogniser dictionary missing",
        "The pronunciation dictionary the exported grammar is checked against cannot be \
         read. It comes from Debian's `pocketsphinx-en-us` package \
         (/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict); give another with \
         --dict FILE or $ROBOTC_SPEECH_DICT.";
    SPEECH_BAD_REFERENCE = "E1003", "exported rule reference undefined",
        "The exporter checks its own output: every rule reference of the exported grammar \
         must name a rule it defines, once. Schemas do not check this. Seeing this code is \
         a defect of the exporter.";
    SPEECH_LEFT_RECURSIVE = "E1004", "speech projection is left-recursive",
        "In the speech projection an input of another modality becomes optional (the click \
         may supply it), so a rule that starts with an input followed by a reference to \
         itself can begin with itself before any word. Recognisers reject such grammars.";
    SPEECH_EMPTY = "E1005", "nothing can be said",
        "Every alternative of the grammar's root needs another modality (a gesture) or was \
         dropped, so the speech grammar would accept no sentence.";
    AUDIO_MALFORMED = "E1006", "not a readable WAV file",
        "The audio file cannot be read, is not a RIFF WAVE file, or is cut short.";
    AUDIO_FORMAT = "E1007", "unsupported audio format",
        "The recogniser's model takes 16 kHz, mono, 16-bit PCM audio. Convert with \
         `sox IN.wav -r 16000 -c 1 -b 16 OUT.wav`.";
    SPEECH_NOT_BUILT = "E1008", "built without speech recognition",
        "This robotc was built without the `speech` feature, so it cannot decode audio. \
         Build with `cargo build --features speech` (needs Debian's libpocketsphinx-dev).";
    SPEECH_RECOGNISER = "E1009", "the recogniser cannot start",
        "pocketsphinx could not load its model or the exported grammar. The model comes \
         from Debian's `pocketsphinx-en-us` (set $ROBOTC_SPEECH_MODEL for another).";
    AUDIO_EVENT = "E1010", "malformed audio event",
        "An `audio` event of the JSON-lines protocol needs a string `path` naming a WAV \
         file, a string `pcm` (a chunk of live audio), or `\"end\": true` (the live \
         audio stopped).";
    SPEECH_LEXICON_WORD = "W1021", "lexicon word not in the recogniser's dictionary",
        "A verb or noun of the verb lexicon (stdlib/grammars/lexicon.txt) is not in the \
         recogniser's dictionary (the Spanish verbs in an English dictionary). Its \
         commands are left out of the speech grammar; typed and scripted input still \
         takes them.";
    SPEECH_SCENE_WORD = "W1022", "scene word not in the recogniser's dictionary",
        "A word describing something in the scene (a name part, kind, colour or label) is \
         not in the recogniser's dictionary and the letter-to-sound step gave it no \
         pronunciation (the note says why). Spoken descriptions with it are left out; the \
         thing can still be clicked or pointed at.";
    SPEECH_WILDCARD = "W1023", "wildcard approximated in JSGF",
        "JSGF has no wildcard. A `*` of the grammar is written as any word of the grammar, \
         repeated; SRGS keeps it as `GARBAGE`.";
    UNUSED_PARAMETER = "W0201", "unused skill parameter",
        "A skill declares a parameter that neither its conditions nor its body use.";
    PREVIEW_NO_SHAPE = "W1101", "object drawn without a shape",
        "`robotc preview` and `robotc serve` draw each object from its size and shape. \
         This object (or its kind) has no `size`, so the view draws it as a small sphere \
         at its frame; verification also has no collision shape for it. Operators \
         (`human`) are always drawn as a marker and get no warning.";
    PREVIEW_UNVERIFIED = "W1102", "preview without a verified plan",
        "The program has errors before geometric verification (syntax, names, kinds, \
         symbolic preconditions), so no task was verified and the preview shows the cell \
         without paths or joint configurations. Fix the errors it lists; a program that \
         fails only geometric verification is previewed up to the failing target.";
    SERVE_BAD_REQUEST = "E1110", "malformed request to robotc serve",
        "A request to the `robotc serve` API could not be read: the body of a POST is not \
         a JSON object, is not UTF-8, lacks a field the endpoint needs, or the request \
         line or headers are malformed. The reply is HTTP 400 with this code; the session \
         is unchanged. docs/view.md lists each endpoint's fields.";
    SERVE_FORBIDDEN = "E1111", "request from another origin",
        "`robotc serve` answers only pages it served itself: a request whose `Origin` \
         header is not the server's own address (`http://127.0.0.1:PORT`, \
         `http://localhost:PORT`, or the `--host` given), or whose `Host` header names \
         another host, gets HTTP 403. This keeps other web pages open in the browser from \
         commanding the robot. Open the page from the URL the server printed.";
    SERVE_NOT_FOUND = "E1112", "no such resource",
        "`robotc serve` serves only its own page and API (docs/view.md); it never reads \
         files by request path, so any other path (including ones with `..`) gets HTTP \
         404.";
    SERVE_METHOD = "E1113", "method not allowed",
        "The page and `/api/scene`, `/api/state` take GET; `/api/event`, `/api/approve` \
         and `/api/reject` take POST. Any other method gets HTTP 405.";
    SERVE_TOO_LARGE = "E1114", "request too large",
        "A request's headers exceed 16 KiB or its body 64 KiB (an event is a few hundred \
         bytes). The reply is HTTP 413 and the connection is closed.";
    SERVE_NOT_APPROVED = "E1115", "queued commands not approved",
        "In `robotc serve` each queued command is proposed with its verified path and \
         must be approved before `execute` runs the queue (the user approves \
         the previewed plan or re-plans). Approve it, or reject it to take it off the \
         queue. The reply is HTTP 409; the queue is unchanged.";
    AUDIO_CHUNK = "E1116", "malformed live audio chunk",
        "A chunk of live audio (`{\"modality\": \"audio\", \"pcm\": …}` in the events \
         protocol) must be standard base64 (RFC 4648, with padding) of 16-bit \
         little-endian mono samples at 16 kHz: an even number of bytes. The chunk is \
         skipped with this reply; the stream and the session go on (docs/speech.md, \
         *Live audio*).";
    AUDIO_STREAM = "E1117", "live audio stream cannot be read",
        "`robotc repl --audio-stream PATH` reads raw 16 kHz mono 16-bit little-endian \
         samples from PATH (a FIFO, a file, or `-` for standard input) while the session \
         runs. PATH does not exist (exit status 2 before the session starts), or reading \
         it failed (a reply; the audio stream ends, the session goes on and exits with \
         status 1).";
    POSE_UNREACHABLE = "E1200", "named pose out of reach",
        "A `pose NAME: at [..] mm rot [..] deg` in a robot's block is a TCP pose in the \
         cell frame that the arm has no joint solution for: too far, too close, or only \
         with a joint beyond its limits (the message says which). Every named pose is \
         checked at its declaration, used or not, so that `go`, `joint to` and `linear to` \
         it can run; move the pose, or the robot.";
    POSE_JOINTS = "E1201", "named pose's joints do not fit the robot",
        "A `pose NAME: joints [..] deg` gives one angle per joint of the robot, each \
         within that joint's limits (stdlib/robots/MODEL.json, or the URDF). The message \
         says how many joints the robot has, or which joint is out of range and its \
         limits. A robot chosen with `--robot` checks the poses with its own joints.";
    SIGNAL_WRONG_WAY = "E1202", "cell signal used against its direction",
        "A cell's `signal NAME: do N` is an output the program drives (`set`, `reset`, \
         `pulse`); a `signal NAME: di N` is an input it reads (`wait for`, `wait until`). \
         Setting an input or waiting for an output would be refused by the controller (or \
         wait forever), and parts arrive when an input says so (`arrives at belt.P1 when \
         part_present`), never an output: declare the signal with the direction it is wired with, or use \
         the statement that fits it.";
    SIGNAL_CLASH = "E1203", "cell signal number already taken",
        "Two signals of the cell, or a cell signal and one of the tool's, are declared on \
         the same digital output or input (`do 5` twice). One channel carries one meaning: \
         a conveyor on the gripper's valve would move with every grasp. Give each signal \
         its own number, as it is wired.";
    LOOP_UNBOUNDED = "E1210", "`while` without a bound",
        "A `while` on a cell input repeats its body as long as the input reads as the test \
         says, which the compiler cannot know: a loop without a bound has paths of every \
         length, and no finite verification covers them. Give it the most iterations the \
         cell can need (`while not tray_full max 20 { … }`): every iteration up to the \
         bound is verified, and the loop ends after it even if the input still reads so.";
    ELSE_WITHOUT_IF = "E1211", "`else` without an `if`",
        "An `else { … }` block is the other arm of the `if` block right before it in the \
         same block of statements. Without one it has no test to be the other arm of: \
         put it right after the `if`'s closing brace, or drop it.";
    TOO_MANY_PATHS = "E1212", "too many different states after branches",
        "Verification follows every path a program can take: after an `if` (or a \
         `while`) whose arms leave the cell different (an object in another place), every \
         later statement is checked once per state. A task whose branches leave more \
         than 64 different states at once is refused rather than checked in part. Make \
         the arms end alike, move the varying part into fewer branches, or lower a \
         loop's bound.";
    PATHS_DISAGREE = "E1213", "a statement after a branch moves differently on different paths",
        "When the arms of an `if` leave the same objects in the same places, the \
         statements after it are one piece of code for every path. If the arms leave the \
         robot in different poses, a later motion can need a different joint solution \
         on each path, which one piece of code cannot carry. End the arms at the same \
         pose (`go home` in each), or make the arms' worlds differ so that each path has \
         its own code.";
    BINDING_NO_CANDIDATE = "E1220", "no candidate of a binding works for the statements after it",
        "`let p = any KIND` and `CALL … any KIND as p` name the object lowering chose, for \
         the later statements of the same block. The choice is verified with them: when a \
         later statement fails for the chosen object, lowering takes the next candidate \
         and lowers the rest of the block again. This error says that every candidate \
         was tried and each made a later statement fail; the notes say, per candidate, \
         which line failed and why. Change the later statements so that one candidate \
         can satisfy them, or declare an object of the kind that can.";
    BINDING_OUT_OF_SCOPE = "E1221", "a bound name used outside its block",
        "A name bound by `let p = any KIND` or `… as p` exists for the statements after it \
         in the same block (a task's body, a loop's body, an arm of an `if`), and ends with \
         that block: after an `if` the program may have taken the other arm, where `p` was \
         never chosen, and after a loop each iteration chose its own. Use the name inside \
         the block, or choose again where it is needed.";
    BINDING_REBOUND = "E1222", "a name bound twice",
        "A block's bound names (`let p = …`, `… as p`, a `for` variable) are each bound \
         once where they are visible: binding `p` again while the first `p` is still \
         visible (later in the same block, or in a block inside it) would make a later \
         statement mean one object or the other depending on where it stands. Give the \
         second choice a name of its own.";
    BINDING_SHADOWS = "E1223", "a bound name that is already a name of the cell",
        "`let p = …` and `… as p` give a name to an object lowering chooses; a name the \
         cell already declares (an object or a region) would then mean two things in the \
         statements after it. Choose a name the cell does not use.";
    LET_NOT_ANY = "E1224", "`let` without `any KIND`",
        "`let NAME = any KIND` names an object the compiler chooses among the objects of a \
         kind, verified with the statements that use it. A `let` of anything else (an \
         object's own name, a slot, a number) has nothing to choose: write the object's \
         name where it is used, or `let p = any KIND` to let the compiler choose.";
    ARRIVAL_KIND = "E1225", "a kind that cannot arrive",
        "`arrives at OBJECT.SLOT when SIGNAL` says that parts of a kind come into the cell \
         by themselves (on a conveyor) and are sensed by a cell input. Only a part can \
         arrive: the robot picks up what arrives and takes it away, which a tool, a \
         fixture (`misc`), a bench, a machine or a human cannot be, and a part declared \
         `fixed` never leaves its place. Declare the kind as a part, or drop the arrival.";
    ARRIVAL_PLACE_MOVES = "E1226", "an arrival place the robot can move",
        "The slot where parts arrive is watched by a sensor mounted in the cell (a \
         light barrier at the end of a belt). A slot of a part or a tool, or of something \
         standing on one, moves when the robot moves that part, and the sensor would no \
         longer see the place. Let the parts arrive in a slot of a fixture (`misc`), a \
         bench or a machine.";
    ARRIVAL_OCCUPIED = "E1227", "a part arrives where another still is",
        "When a `wait for SIGNAL` completes, the next part of the kind that arrives on \
         that signal (`arrives at belt.P1 when part_present`) is in its slot. If the part \
         that arrived before (or anything else) is still in that slot at that point, the \
         real part would be pushed onto it by the belt, or the sensor would report the \
         old part again: either way the cell would not be what verification assumed. Take \
         the part away (`pick any widget as p` … `place p at …`) before waiting for the \
         next; on the path that keeps it, the message says which.";
    ARRIVALS_TOO_MANY = "E1228", "too many arrivals to verify",
        "Each part that can arrive is an object of its own in verification (`widget#1`, \
         `widget#2`, …), as many as the tasks can wait for: every `wait for SIGNAL` counted \
         once per iteration of the loops around it. A kind that would need more than 1000 \
         is refused rather than verified in part. Lower the bounds of the loops around the \
         `wait for` (`while … max N`, `repeat N`).";
    ARRIVAL_SIGNAL_SHARED = "E1229", "two kinds arrive on one signal",
        "When `wait for SIGNAL` completes, a part of the kind that arrives on that signal \
         appears in its slot. Two kinds on one signal would leave the compiler to guess \
         which one came, and verification would hold for one guess only. Give each \
         arriving kind its own sensor (its own `di` signal).";
    ACHIEVE_CONTRADICTION = "E1300", "the goal contradicts itself",
        "An `achieve` asks for conditions that cannot all hold at once: one object in two \
         places, two objects in one slot (a slot holds one object), a condition and its \
         negation, the gripper holding two objects, or `false`. The message names the two \
         conditions that clash, the smallest part of the goal that cannot hold. Drop or \
         correct one of them.";
    ACHIEVE_UNMOVABLE = "E1301", "the goal needs an object moved that no allowed skill moves",
        "A condition of the goal is false now and can only become true by moving an \
         object, but none of the skills the `achieve` may call (its `using` list, or the \
         standard moving skills move, pick, place, putin and stack) takes an object of \
         that kind and moves it: a bench or a machine, or a part when `using` names no \
         skill that picks parts. Allow a skill that moves it, or drop the condition.";
    ACHIEVE_NO_BUFFER = "E1302", "no free location for an object on the way",
        "The goal has a cycle: each object of it stands on the goal slot of another, so \
         one of them must be set down somewhere else first. No location may take it: every \
         `buffer` is occupied (or, without `buffer`, every slot that is not a goal). The \
         gripper is no buffer: while it holds one object it can pick no other. The message \
         names the cycle's conditions. Name a free location with `buffer`.";
    ACHIEVE_GEOMETRY = "E1303", "every plan for the goal needs a step the robot cannot execute",
        "The planner found shortest plans for the `achieve`, but geometric verification \
         could not execute one of their steps (out of reach, a joint limit, a collision); \
         each such step was excluded from the state it was planned in (a step whose object \
         is too heavy to carry: every call that moves it, in every state) and the planner \
         searched again, until no plan was left (or the number of replans reached its \
         bound). The notes list the excluded steps and why each failed. When every excluded \
         step failed the same way (the one buffer out of reach for every block), that \
         failure is reported instead, once, under its own code. Move the robot or the \
         locations, or name other buffers.";
    ACHIEVE_TOO_LONG = "E1304", "the shortest plan exceeds `within`",
        "`achieve … within N steps` bounds the plan's length, and the shortest plan that \
         reaches the goal has more steps than that. The note shows the shortest plan. \
         Raise the bound, or ask for less.";
    ACHIEVE_BUDGET = "E1305", "the planner's search budget ran out",
        "The search for a plan makes at most a fixed number of states (docs/planning.md) \
         and, with `budget T`, runs at most that long; it stopped before it found a plan or \
         proved there is none. A goal over many objects with few buffers can need many \
         states. Split the goal into several `achieve`s, name the buffers, or raise the \
         `budget`.";
    ACHIEVE_MALFORMED = "E1306", "malformed `achieve`",
        "An `achieve` is `achieve CONDITION` or `achieve for VARS in LISTS { CONDITION }`, \
         the condition a conjunction of possibly negated conditions (no `or`), followed by \
         options: `using SKILL, …`, `buffer LOCATION, …` (slots or regions), `within N \
         steps` and `budget TIME`. The message says which part does not fit.";
    ACHIEVE_UNREACHABLE = "E1307", "no plan reaches the goal",
        "No sequence of calls of the allowed skills makes the goal true from the state \
         before the `achieve`: the planner searched every state reachable with them. The \
         diagnostic points at the smallest part of the goal it found unreachable on its \
         own (one condition), or says that each condition is reachable alone but not all \
         together. Check what the allowed skills ensure, and where the objects are.";
    PDDL_NO_FORM = "E1310", "the goal has no PDDL form",
        "`robotc plan --emit-pddl` writes an `achieve`'s problem as STRIPS PDDL (docs/planning.md): \
         where each object is, what the hand holds, which places are free, and the allowed \
         skills as actions. Some goals and skills have no such form: a negated goal \
         condition, a condition with `or`, a skill whose precondition is negated and changes \
         during the plan, an object with several slots whose `clear` a skill reads (STRIPS \
         cannot count). robotc itself still plans the goal; only the export is refused, \
         with the condition that has no form.";
    UNKNOWN_GOAL = "E1320", "`achieve NAME` names no declared goal",
        "`achieve NAME` with a bare name reaches the goal declared as `goal NAME = \
         CONDITION` in the program (or means the condition `hand_empty`, or a fact declared \
         without parameters). The name is none of these: a misspelt goal, or one not \
         declared. The help suggests the nearest declared goal; otherwise declare it, or \
         write the condition itself after `achieve`.";
}

/// The entry of a code, if it exists (case-insensitive).
pub fn lookup(code: &str) -> Option<&'static CodeInfo> {
    CODES.iter().find(|c| c.code.0.eq_ignore_ascii_case(code))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_sorted_and_well_formed() {
        for w in CODES.windows(2) {
            let (a, b) = (w[0].code.0, w[1].code.0);
            assert!(a[1..] != b[1..], "duplicate number {a} {b}");
        }
        for c in CODES {
            assert_eq!(c.code.0.len(), 5);
            assert!(c.code.0.starts_with('E') || c.code.0.starts_with('W'));
            assert!(!c.explanation.is_empty());
        }
    }
}
