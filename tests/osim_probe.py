"""OpenSim 4.6 probe, run as its own process (``python tests/osim_probe.py < request.json``).

The ``opensim`` wheel cannot share a process with ``casadi`` (its bundled CasADi clashes with
CasADi 3.8's symbols), so the tests ask OpenSim here, importing nothing of fesmsk, and
compare its answers with fesmsk's in the test process. Request (JSON on stdin)::

    {"model": "path.osim",
     "states": [{"q": {coord: value}, "u": {coord: value}, "udot": {coord: value}}, ...],
     "assemble": {"crank": value} | null,
     "points": [["/bodyset/shank_r", [x, y, z]], ...],
     "table": "motion.mot" | null,
     "muscles": {"states": [{coord: value}], "coordinates": [coord, ...],
                 "forces": [{"q": {...}, "u": {...}, "activation": a}]} | null,
     "simulate": {"q": {...}, "u": {...}, "times": [...], "accuracy": 1e-10} | null,
     "inverse_dynamics": {"motion": "motion.mot", "times": [...]} | null,
     "visuals": true | null,
     "equilibrium": {"states": [{"q": {...}, "activation": a}],
                     "rates": [{"q": {...}, "u": {...}, "activation": a,
                                "tendon_force_norm": [per muscle]}]} | null}

or, without a model, ``{"curves": {"fibre_length": [...], "fibre_velocity": [...],
"force_velocity": [...], "tendon_length": [...], "tendon_force": [...]}}``: the values of
DeGrooteFregly2016Muscle's curve functions.

Answer (JSON, the last line of stdout): the coordinate names in mobility order; per state the mass matrix
(``SimbodyMatterSubsystem.calcM``) and the inverse-dynamics generalized forces
(``InverseDynamicsSolver``, gravity included) in that order; after assembling with the given
coordinates locked at their values, every coordinate's value and the ground positions of
``points``; the column labels and row count of ``table`` read as an OpenSim
``TimeSeriesTable``; the coordinates at ``times`` of a forward simulation (``Manager``, no
actuators) from the given state, the coordinates not given kept locked.
"""

import json
import sys

import opensim as osim


def main():
    req = json.load(sys.stdin)
    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()             # no opensim.log in the folder the tests run in
    if req.get("curves"):
        # DeGrooteFregly2016Muscle's own curve functions (default properties), no model
        cr = req["curves"]
        mu = osim.DeGrooteFregly2016Muscle()
        mu.finalizeFromProperties()
        sys.stdout.write("\n" + json.dumps({"curves": {
            "active": [mu.calcActiveForceLengthMultiplier(x) for x in cr["fibre_length"]],
            "passive": [mu.calcPassiveForceMultiplier(x) for x in cr["fibre_length"]],
            "velocity": [mu.calcForceVelocityMultiplier(v) for v in cr["fibre_velocity"]],
            "velocity_inverse": [mu.calcForceVelocityInverseCurve(f)
                                 for f in cr["force_velocity"]],
            "tendon": [mu.calcTendonForceMultiplier(x) for x in cr["tendon_length"]],
            "tendon_inverse": [mu.calcTendonForceLengthInverseCurve(f)
                               for f in cr["tendon_force"]]}}) + "\n")
        return
    sink = None
    if req.get("visuals"):                   # OpenSim's "Couldn't find file" warnings
        sink = osim.StringLogSink()
        osim.Logger.addSink(sink)
        osim.Logger.setLevelString("warn")
    model = osim.Model(req["model"])
    state = model.initSystem()
    cs = model.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    # mobility order: OpenSim's Coordinate -> (mobilized body, q index)
    order = sorted(range(len(coords)), key=lambda i: (coords[i].getBodyIndex(),
                                                       coords[i].getMobilizerQIndex()))
    names = [coords[i].getName() for i in order]
    out = {"coordinates": names, "states": [], "constraints": model.getNumConstraints()}
    ids = osim.InverseDynamicsSolver(model)
    forces = model.getForceSet()
    for i in range(forces.getSize()):        # the multibody alone: muscles apply nothing
        forces.get(i).setAppliesForce(state, False)
    for st in req.get("states", []):
        for c in coords:
            # a locked coordinate ignores setValue; the state is set as given (a locked ankle
            # is given at its locked value), not as initSystem's assembly left it
            c.setLocked(state, False)
            c.setValue(state, float(st["q"].get(c.getName(), 0.0)), False)
            c.setSpeedValue(state, float(st["u"].get(c.getName(), 0.0)))
        model.realizeDynamics(state)
        M = osim.Matrix()
        model.getMatterSubsystem().calcM(state, M)
        udot = osim.Vector(len(names), 0.0)
        for k, n in enumerate(names):
            udot.set(k, float(st["udot"].get(n, 0.0)))
        tau = ids.solve(state, udot)
        out["states"].append({
            "M": [[M.get(i, j) for j in range(M.ncol())] for i in range(M.nrow())],
            "tau": [tau.get(i) for i in range(tau.size())]})
    if req.get("assemble") is not None:
        for c in coords:
            if c.getName() in req["assemble"]:
                c.setDefaultValue(float(req["assemble"][c.getName()]))
                c.setDefaultLocked(True)
            elif "guess" in req and c.getName() in req["guess"]:
                c.setDefaultValue(float(req["guess"][c.getName()]))
        model.set_assembly_accuracy(float(req.get("accuracy", 1e-12)))
        state = model.initSystem()
        model.assemble(state)               # the constraints, from the default values
        model.realizePosition(state)
        out["assembled"] = {c.getName(): c.getValue(state) for c in
                            [model.getCoordinateSet().get(i)
                             for i in range(model.getCoordinateSet().getSize())]}
        pts = []
        for path, p in req.get("points", []):
            frame = model.getComponent(path)
            g = osim.PhysicalFrame.safeDownCast(frame).findStationLocationInGround(
                state, osim.Vec3(*p))
            pts.append([g.get(0), g.get(1), g.get(2)])
        out["points"] = pts
    if req.get("simulate"):
        # forward simulation, no actuators and no muscle forces: gravity and the constraints (Simbody projects
        # onto the constraint manifold), from the given loop-consistent state
        sim = req["simulate"]
        model.set_assembly_accuracy(1e-12)
        state = model.initSystem()
        fs = model.getForceSet()
        for i in range(fs.getSize()):        # passive: no muscle forces either
            fs.get(i).setAppliesForce(state, False)
        for c in coords:             # given: set; not given: at its default, locked
            c.setLocked(state, False)
            c.setValue(state, float(sim["q"].get(c.getName(), c.getDefaultValue())), False)
            c.setSpeedValue(state, float(sim["u"].get(c.getName(), 0.0)))
        for c in coords:
            if c.getName() not in sim["q"]:
                c.setLocked(state, True)
        model.realizeVelocity(state)
        manager = osim.Manager(model)
        manager.setIntegratorAccuracy(float(sim.get("accuracy", 1e-10)))
        state.setTime(0.0)
        manager.initialize(state)
        traj = []
        for t in sim["times"]:
            if t > 0:
                state = manager.integrate(float(t))
            traj.append({c.getName(): c.getValue(state) for c in coords})
        out["trajectory"] = traj
    if req.get("muscles"):
        # muscle-tendon lengths and moment arms (OpenSim's GeometryPath) at given coordinates
        mreq = req["muscles"]
        state = model.initSystem()
        cons = model.getConstraintSet()
        for i in range(cons.getSize()):      # the open chain: OpenSim's MomentArmSolver
            cons.get(i).setIsEnforced(state, False)   # would couple the loop's coordinates
        muscles = model.getMuscles()
        names_m = [muscles.get(i).getName() for i in range(muscles.getSize())]
        res = []
        for st in mreq["states"]:
            for c in coords:
                c.setLocked(state, False)
                c.setValue(state, float(st.get(c.getName(), c.getDefaultValue())), False)
            model.realizePosition(state)
            row = {"length": [muscles.get(i).getLength(state) for i in range(len(names_m))],
                   "moment_arm": {c: [muscles.get(i).computeMomentArm(state, cs.get(c))
                                      for i in range(len(names_m))]
                                  for c in mreq["coordinates"]}}
            res.append(row)
        out["muscle_names"] = names_m
        out["muscles"] = res
        if mreq.get("forces"):
            # forces at given coordinates, speeds and activation (rigid tendon): the active
            # fibre force along the tendon, the passive one, and the MTU length and speed
            frows = []
            for st in mreq["forces"]:
                for c in coords:
                    c.setLocked(state, False)
                    c.setValue(state, float(st["q"].get(c.getName(), c.getDefaultValue())),
                               False)
                    c.setSpeedValue(state, float(st["u"].get(c.getName(), 0.0)))
                for i in range(len(names_m)):
                    muscles.get(i).setActivation(state, float(st["activation"]))
                model.realizeDynamics(state)
                mu = [muscles.get(i) for i in range(len(names_m))]
                frows.append({"active": [m.getActiveFiberForceAlongTendon(state) for m in mu],
                              "passive": [m.getPassiveFiberForceAlongTendon(state)
                                          for m in mu],
                              "length": [m.getLength(state) for m in mu],
                              "speed": [m.getLengtheningSpeed(state) for m in mu]})
            out["forces"] = frows
    if req.get("visuals"):
        # every attached geometry at the default pose: its class, its frame's placement in
        # ground, the mesh file and scale factors; and the mesh files OpenSim could not find
        vis = []
        state = model.initSystem()
        model.realizePosition(state)
        for c in model.getComponentsList():
            kind = c.getConcreteClassName()
            if kind not in ("Mesh", "Brick", "Cylinder", "Sphere"):
                continue
            g = osim.Geometry.safeDownCast(c)
            T = g.getFrame().getTransformInGround(state)
            R = T.R()
            row = {"name": g.getName(), "kind": kind, "frame": g.getFrame().getName(),
                   "p": [T.p().get(i) for i in range(3)],
                   "R": [[R.get(i, j) for j in range(3)] for i in range(3)],
                   "scale": [g.get_scale_factors().get(i) for i in range(3)]}
            if kind == "Mesh":
                row["mesh_file"] = osim.Mesh.safeDownCast(c).get_mesh_file()
            vis.append(row)
        out["visuals"] = vis
        out["log"] = sink.getString()
    if req.get("inverse_dynamics"):
        # OpenSim's inverse dynamics along a .mot (degrees as its header says), the speeds
        # and accelerations by OpenSim's GCV splines of the coordinates (as the ID tool)
        idr = req["inverse_dynamics"]
        state = model.initSystem()
        fs = model.getForceSet()
        for i in range(fs.getSize()):
            fs.get(i).setAppliesForce(state, False)
        storage = osim.Storage(idr["motion"])
        if storage.isInDegrees():
            model.getSimbodyEngine().convertDegreesToRadians(storage)
        splines = osim.GCVSplineSet(5, storage)
        solver = osim.InverseDynamicsSolver(model)
        taus = []
        for t in idr["times"]:
            for k, n in enumerate(names):
                c = cs.get(n)
                c.setLocked(state, False)
                f = splines.get(n) if splines.contains(n) else None
                c.setValue(state, f.calcValue(osim.Vector(1, t)) if f else c.getDefaultValue(),
                           False)
                c.setSpeedValue(state, f.calcDerivative(osim.StdVectorInt([0]),
                                                        osim.Vector(1, t)) if f else 0.0)
            udot = osim.Vector(len(names), 0.0)
            for k, n in enumerate(names):
                f = splines.get(n) if splines.contains(n) else None
                if f:
                    udot.set(k, f.calcDerivative(osim.StdVectorInt([0, 0]), osim.Vector(1, t)))
            model.realizeVelocity(state)
            tau = solver.solve(state, udot)
            taus.append([tau.get(i) for i in range(tau.size())])
        out["inverse_dynamics"] = taus
    if req.get("equilibrium"):
        # compliant tendons (DeGrooteFregly2016Muscle, explicit tendon-force state): the
        # muscle-tendon equilibrium by Model.equilibrateMuscles at given coordinates and
        # activation, and the tendon-force derivative at given state and normalised force
        eqr = req["equilibrium"]
        state = model.initSystem()
        muscles = model.getMuscles()
        mu = [osim.DeGrooteFregly2016Muscle.safeDownCast(muscles.get(i))
              for i in range(muscles.getSize())]
        out["muscle_names"] = [m.getName() for m in mu]

        def put(st):
            for c in coords:
                c.setLocked(state, False)
                c.setValue(state, float(st["q"].get(c.getName(), c.getDefaultValue())), False)
                c.setSpeedValue(state, float(st.get("u", {}).get(c.getName(), 0.0)))
            for m in mu:
                m.setActivation(state, float(st["activation"]))
        rows = []
        for st in eqr.get("states", []):
            put(st)
            model.equilibrateMuscles(state)
            model.realizeDynamics(state)
            rows.append({"tendon_force_norm": [m.getNormalizedTendonForce(state) for m in mu],
                         "residual": [m.getEquilibriumResidual(state) for m in mu]})
        out["equilibrium"] = rows
        rates = []
        for st in eqr.get("rates", []):
            put(st)
            for m, f in zip(mu, st["tendon_force_norm"]):
                m.setNormalizedTendonForce(state, float(f))
            model.realizeAcceleration(state)
            rates.append([m.getNormalizedTendonForceDerivative(state) for m in mu])
        out["rates"] = rates
    if req.get("table"):
        table = osim.TimeSeriesTable(req["table"])
        out["table_columns"] = list(table.getColumnLabels())
        out["table_rows"] = table.getNumRows()
    sys.stdout.write("\n" + json.dumps(out) + "\n")    # the last line is the answer


if __name__ == "__main__":
    main()
