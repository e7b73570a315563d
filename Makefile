# make figures: environment (if needed), the paper studies, the figures.
# make test:    environment (if needed), the test suite.
# make fuzz:    the fuzzers' long profile.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
RUNS   := results/runs
FIGS   := results/figures
AUXBEAR := $(BIN)/auxbear

.PHONY: env figures controllers digital-delay test test-fast fuzz lint bench clean

env: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,cluster,report,ross]'
	touch $(STAMP)

$(RUNS)/%.h5: studies/%.yaml $(STAMP) auxbear/*.py auxbear/*/*.py
	@mkdir -p $(RUNS)
	$(AUXBEAR) run $< -o $@ --force -j 2

MAPS_DEPS := $(STAMP) auxbear/*.py auxbear/*/*.py

# Basin of attraction over the disturbance of eq. 15 (beta x V), Table 1 system.
$(RUNS)/map-beta-v.h5: $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --beta-range -180:175:72 --v-range 0.05:0.5:10 -o $@ --force -j 2

# Sensitivity: where persistent rub exists against mount damping (V = 0.3 m/s).
$(RUNS)/map-damping-beta.h5: $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --axis initial.beta_deg=-180:175:72 --axis mount.damping=2500:20000:8 -o $@ --force -j 2

# Which actuation phases recover the Figure 4 rub (Figures 7 and 8 need one).
$(RUNS)/map-phase.h5: studies/paper-fig7-phase-map-base.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --axis actuation.phase_deg=-180:170:36 --axis actuation.start=0,0.01,0.05 --refine 0 -o $@ --force -j 2

# Active control: the supervisor's recovery over its orbit amplitude x phase, over the
# contact modes of the beta x V map, and against the error of its unbalance phase reference.
$(RUNS)/map-supervisor-amp-phase.h5: studies/control-supervisor.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --axis supervisor.phase_deg=-180:165:24 --axis supervisor.amplitude=2.5e-5:1.5e-4:6 --refine 1 -o $@ --force -j 2

$(RUNS)/map-supervisor-modes.h5: studies/control-supervisor.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --beta-range -180:175:72 --v-range 0.05:0.5:10 -o $@ --force -j 2

$(RUNS)/map-supervisor-phase-error.h5: studies/control-supervisor.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --axis supervisor.phase_error_deg=-180:170:36 --refine 0 -o $@ --force -j 2

# Attractors: the Figure 4 rub's orbit, its scan over parameters, branches by continuation.
$(RUNS)/orbit-fig4.h5: studies/paper-fig4.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) orbit $< -o $@

$(RUNS)/branch-w_I.h5: studies/paper-fig4.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) continue $< --param magnetic_bearing.w_I=10:0.5 -o $@

$(RUNS)/branch-speed.h5: studies/paper-fig4.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) continue $< --param rotor.speed=1000:1500 -o $@

$(RUNS)/branch-eccentricity.h5: studies/paper-fig4.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) continue $< --param rotor.eccentricity=1e-4:3e-5 -o $@

$(RUNS)/branch-damping.h5: studies/paper-fig4.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) continue $< --param mount.damping=2500:30000 -o $@

ATTRACTORS := $(RUNS)/orbit-fig4.h5 $(RUNS)/branch-w_I.h5 $(RUNS)/branch-speed.h5 \
              $(RUNS)/branch-eccentricity.h5 $(RUNS)/branch-damping.h5

# Disturbances and basin statistics: Monte Carlo basin stability of eq. 15's disturbance and
# of base shocks from levitation (with and without the supervisor), the fractions along the
# mount damping, a base-shock map, and a 200 x 200 beta x V map for the basin structure.
SHOCK_DISTS := --dist disturbance.direction_deg=uniform:-180:180 --dist disturbance.peak_g=uniform:5:40 \
               --dist rotor.unbalance_phase_deg=uniform:-180:180
BETA_V_DISTS := --dist initial.beta_deg=uniform:-180:180 --dist initial.V=uniform:0.05:0.5

$(RUNS)/mc-beta-v.h5: $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --sample 3000 $(BETA_V_DISTS) --precision 0.025 -o $@ --force -j 2

$(RUNS)/mc-shock.h5: studies/shock.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --sample 3000 $(SHOCK_DISTS) --precision 0.03 -o $@ --force -j 2

$(RUNS)/mc-shock-supervisor.h5: studies/shock-supervisor.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --sample 3000 $(SHOCK_DISTS) --precision 0.03 -o $@ --force -j 2

$(RUNS)/mc-damping.h5: $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --sample 400 $(BETA_V_DISTS) --over mount.damping=2000:5000:7 --precision 0.05 -o $@ --force -j 2

$(RUNS)/map-shock.h5: studies/shock.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --axis disturbance.direction_deg=-180:175:72 --axis disturbance.peak_g=5:40:15 -o $@ --force -j 2

$(RUNS)/map-beta-v-200.h5: $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --beta-range -180:178.2:200 --v-range 0.05:0.5:200 -o $@ --force -j 2

# Drops: the magnetic bearing fails under gravity; where backward whirl happens, on a dry
# ring (drop-dry) and on a rolling touchdown bearing whose race spins up (drop).
# (drop.h5 comes from studies/drop.yaml by the pattern rule above)
DROP_FRICTION := --axis contact.friction=0.05:0.35:7
$(RUNS)/map-drop-speed-friction.h5: studies/drop.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case drop-dry --axis rotor.speed=200:1400:7 $(DROP_FRICTION) --refine 0 -o $@ --force -j 2

$(RUNS)/map-drop-damping-friction.h5: studies/drop.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case drop-dry --axis mount.damping=500:20000:7 $(DROP_FRICTION) --refine 0 -o $@ --force -j 2

$(RUNS)/map-drop-race.h5: studies/drop.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case drop --axis rotor.speed=200:1400:7 $(DROP_FRICTION) --refine 0 -o $@ --force -j 2

# The drop to rest over friction and mount damping (issue 28): each cell followed to 10 rad/s
# on the paper's ring, its time to rest and its peak race temperature.
$(RUNS)/map-drop-to-rest.h5: studies/drop-to-rest.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case ring --axis auxiliary_bearings.AB.contact.friction=0.05:0.3:6 --axis auxiliary_bearings.AB.mount.damping=500:20000:6 --refine 0 -o $@ --force -j 2

DROPS := $(RUNS)/drop.h5 $(RUNS)/map-drop-speed-friction.h5 $(RUNS)/map-drop-damping-friction.h5 \
         $(RUNS)/map-drop-race.h5 $(RUNS)/drop-to-rest.h5 $(RUNS)/map-drop-to-rest.h5 \
         $(RUNS)/drop-sequence.h5 $(RUNS)/flywheel-coast.h5

# Rotor systems: the two-bearing rigid rotor's tilting rub and its open-loop recovery; the
# flexible shaft above its first bending critical. (rigid-conical.h5 and flexible-shaft.h5
# come from the pattern rule; their system files are prerequisites here.)
$(RUNS)/rigid-conical.h5 $(RUNS)/rigid-supervised.h5 $(RUNS)/rigid-drop.h5: studies/systems/rigid-two-bearing.yaml
$(RUNS)/flexible-shaft.h5 $(RUNS)/flexible-drop.h5: studies/systems/flexible-shaft.yaml

$(RUNS)/map-rigid-beta-v.h5: studies/rigid-conical.yaml studies/systems/rigid-two-bearing.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case conical --beta-range -180:170:36 --v-range 0.05:0.5:10 -o $@ --force -j 2

$(RUNS)/map-rigid-recovery.h5: studies/rigid-recovery-base.yaml studies/systems/rigid-two-bearing.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case one-bearing --axis actuation.phase_deg=-180:170:36 --axis actuation.amplitude=2.5e-5:2.5e-4:10 -o $@ --force -j 2

$(RUNS)/map-rigid-recovery-both.h5: studies/rigid-recovery-base.yaml studies/systems/rigid-two-bearing.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case both-bearings --axis actuation.A.phase_deg=-180:165:24 --axis actuation.B.phase_deg=-180:165:24 -o $@ --force -j 2

$(RUNS)/map-flexible-beta-v.h5: studies/flexible-shaft.yaml studies/systems/flexible-shaft.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case conical --beta-range -180:165:24 --v-range 0.1:1.0:10 -o $@ --force -j 2

$(RUNS)/map-flexible-beta-v-cylindrical.h5: studies/flexible-shaft.yaml studies/systems/flexible-shaft.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case cylindrical --beta-range -180:165:24 --v-range 0.1:1.0:10 -o $@ --force -j 2

RIGID_SHOCK_DISTS := --dist disturbance.direction_deg=uniform:-180:180 --dist disturbance.peak_g=uniform:5:40

$(RUNS)/mc-rigid-shock.h5: studies/rigid-shock.yaml studies/systems/rigid-two-bearing.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --sample 3000 $(RIGID_SHOCK_DISTS) --precision 0.03 -o $@ --force -j 2

$(RUNS)/mc-rigid-shock-supervisor.h5: studies/rigid-shock-supervisor.yaml studies/systems/rigid-two-bearing.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --sample 3000 $(RIGID_SHOCK_DISTS) --precision 0.03 -o $@ --force -j 2

ROTORS := $(RUNS)/rigid-conical.h5 $(RUNS)/rigid-supervised.h5 $(RUNS)/rigid-drop.h5 \
          $(RUNS)/map-rigid-beta-v.h5 $(RUNS)/map-rigid-recovery.h5 \
          $(RUNS)/map-rigid-recovery-both.h5 $(RUNS)/flexible-shaft.h5 $(RUNS)/map-flexible-beta-v.h5 \
          $(RUNS)/map-flexible-beta-v-cylindrical.h5 $(RUNS)/mc-rigid-shock.h5 \
          $(RUNS)/mc-rigid-shock-supervisor.h5 $(RUNS)/flexible-drop.h5

STATISTICS := $(RUNS)/mc-beta-v.h5 $(RUNS)/mc-shock.h5 $(RUNS)/mc-shock-supervisor.h5 \
              $(RUNS)/mc-damping.h5 $(RUNS)/map-shock.h5 $(RUNS)/map-beta-v-200.h5

CONTROL := $(RUNS)/control-laws.h5 $(RUNS)/control-supervisor.h5 $(RUNS)/map-supervisor-amp-phase.h5 \
           $(RUNS)/map-supervisor-modes.h5 $(RUNS)/map-supervisor-phase-error.h5

# Controllers as data (issue 29): the PD rub orbit (an attractor), the zone-A PID's basin.
$(RUNS)/orbit-controller-pd.h5: studies/controller-pd.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	rm -f $@
	$(AUXBEAR) orbit $< -o $@

$(RUNS)/map-controller-zone-a.h5: studies/controller-zone-a.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --beta-range -180:175:72 --v-range 0.05:0.5:10 -o $@ --force -j 2

# Digital control (issue 29): the zone-A PID at 10 kHz with one sample of delay, its orbit and
# its basin (docs/guide/digital.md).
$(RUNS)/orbit-controller-digital.h5: studies/controller-digital.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	rm -f $@
	$(AUXBEAR) orbit $< -o $@

$(RUNS)/map-controller-digital.h5: studies/controller-digital.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --beta-range -180:175:72 --v-range 0.05:0.5:10 -o $@ --force -j 2

CONTROLLERS := $(RUNS)/controller-pd.h5 $(RUNS)/controller-zone-a.h5 \
               $(RUNS)/orbit-controller-pd.h5 $(RUNS)/map-controller-zone-a.h5 \
               $(RUNS)/controller-digital.h5 $(RUNS)/orbit-controller-digital.h5 \
               $(RUNS)/map-controller-digital.h5

controllers: $(CONTROLLERS)
	@mkdir -p $(FIGS)
	$(AUXBEAR) sensitivity studies/paper-fig4.yaml --plot $(FIGS)/sensitivity-paper.png
	$(AUXBEAR) sensitivity studies/controller-pd.yaml --plot $(FIGS)/sensitivity-pd.png
	$(AUXBEAR) sensitivity studies/controller-zone-a.yaml --plot $(FIGS)/sensitivity-zone-a.png
	$(AUXBEAR) basin $(RUNS)/map-controller-zone-a.h5 -o $(FIGS)/map-controller-zone-a.png
	$(AUXBEAR) show $(RUNS)/controller-pd.h5
	$(AUXBEAR) show $(RUNS)/controller-zone-a.h5
	$(AUXBEAR) show $(RUNS)/map-controller-zone-a.h5
	$(AUXBEAR) sensitivity studies/controller-digital.yaml --f-max 5000 --plot $(FIGS)/sensitivity-digital.png
	$(AUXBEAR) basin $(RUNS)/map-controller-digital.h5 -o $(FIGS)/map-controller-digital.png
	$(AUXBEAR) show $(RUNS)/controller-digital.h5
	$(AUXBEAR) show $(RUNS)/map-controller-digital.h5

# How much computation delay turns the paper's transient rubs persistent (issue 29): the
# levitated loop's margin, the rub orbit's multipliers and Figure 4's class over the delay,
# one table (about 2 minutes; docs/guide/digital.md).
digital-delay: $(STAMP)
	$(BIN)/python studies/digital_delay.py


# Notch studies (issue 29, docs/guide/notch.md), in lines of their own. The paper rotor's PD
# with a notch at its rub's 3 Omega line (its map to 0.4 s: at 0.2 s 33 of its rubs are still
# settling onto their stable orbit, unresolved), beside the PD's own basin (the same at 0.2
# and 0.4 s). The flexible rotor with a notch at its first bending mode is unstable, so auxbear
# run refuses studies/flexible-notch.yaml and only modes and sensitivity read it; with a
# phase lead there instead (studies/flexible-lead.yaml), its knocks and beta x V maps.
$(RUNS)/orbit-controller-pd-notch.h5: studies/controller-pd-notch.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	rm -f $@
	$(AUXBEAR) orbit $< -o $@

$(RUNS)/map-controller-pd-notch.h5: studies/controller-pd-notch.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --beta-range -180:175:72 --v-range 0.05:0.5:10 --t-end 0.4 -o $@ --force -j 2

$(RUNS)/map-controller-pd.h5: studies/controller-pd.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --beta-range -180:175:72 --v-range 0.05:0.5:10 -o $@ --force -j 2

$(RUNS)/flexible-lead.h5: studies/systems/flexible-shaft.yaml

$(RUNS)/map-flexible-lead.h5: studies/flexible-lead.yaml studies/systems/flexible-shaft.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case conical --beta-range -180:165:24 --v-range 0.1:1.0:10 -o $@ --force -j 2

$(RUNS)/map-flexible-lead-cylindrical.h5: studies/flexible-lead.yaml studies/systems/flexible-shaft.yaml $(MAPS_DEPS)
	@mkdir -p $(RUNS)
	$(AUXBEAR) map --base $< --case cylindrical --beta-range -180:165:24 --v-range 0.1:1.0:10 -o $@ --force -j 2

NOTCH := $(RUNS)/controller-pd-notch.h5 $(RUNS)/orbit-controller-pd-notch.h5 \
         $(RUNS)/map-controller-pd-notch.h5 $(RUNS)/map-controller-pd.h5 $(RUNS)/flexible-lead.h5 \
         $(RUNS)/map-flexible-lead.h5 $(RUNS)/map-flexible-lead-cylindrical.h5

.PHONY: controllers-notch
controllers: controllers-notch

controllers-notch: $(NOTCH)
	@mkdir -p $(FIGS)
	$(AUXBEAR) sensitivity studies/controller-pd-notch.yaml --plot $(FIGS)/sensitivity-pd-notch.png
	$(AUXBEAR) basin $(RUNS)/map-controller-pd-notch.h5 -o $(FIGS)/map-controller-pd-notch.png
	$(AUXBEAR) basin $(RUNS)/map-controller-pd.h5 -o $(FIGS)/map-controller-pd.png
	$(AUXBEAR) show $(RUNS)/controller-pd-notch.h5
	$(AUXBEAR) show $(RUNS)/map-controller-pd-notch.h5
	$(AUXBEAR) show $(RUNS)/map-controller-pd.h5
	$(AUXBEAR) modes studies/systems/flexible-shaft.yaml
	$(AUXBEAR) modes studies/flexible-notch.yaml --static-correction
	$(AUXBEAR) sensitivity studies/flexible-notch.yaml
	$(AUXBEAR) modes studies/flexible-lead.yaml
	$(AUXBEAR) sensitivity studies/systems/flexible-shaft.yaml --plot $(FIGS)/sensitivity-flexible.png
	$(AUXBEAR) sensitivity studies/flexible-lead.yaml --plot $(FIGS)/sensitivity-flexible-lead.png
	$(AUXBEAR) figure forces $(RUNS)/flexible-lead.h5 -o $(FIGS)/flexible-lead.png
	$(AUXBEAR) basin $(RUNS)/map-flexible-lead.h5 -o $(FIGS)/map-flexible-lead.png
	$(AUXBEAR) basin $(RUNS)/map-flexible-lead-cylindrical.h5 -o $(FIGS)/map-flexible-lead-cylindrical.png
	$(AUXBEAR) show $(RUNS)/flexible-lead.h5

figures: $(RUNS)/paper-fig3.h5 $(RUNS)/paper-fig4.h5 $(RUNS)/paper-fig6.h5 $(RUNS)/paper-fig7.h5 \
         $(RUNS)/map-beta-v.h5 $(RUNS)/map-damping-beta.h5 $(RUNS)/map-phase.h5 $(CONTROL) $(ATTRACTORS) \
         $(STATISTICS) $(DROPS) $(ROTORS) controllers
	@mkdir -p $(FIGS)
	$(AUXBEAR) figure 3 $(RUNS)/paper-fig3.h5 -o $(FIGS)/fig3.png
	$(AUXBEAR) figure 4 $(RUNS)/paper-fig4.h5 -o $(FIGS)/fig4.png
	$(AUXBEAR) figure 5 $(RUNS)/paper-fig4.h5 -o $(FIGS)/fig5.png
	$(AUXBEAR) figure 6 $(RUNS)/paper-fig6.h5 -o $(FIGS)/fig6.png
	$(AUXBEAR) figure 7 $(RUNS)/paper-fig7.h5 -o $(FIGS)/fig7.png
	$(AUXBEAR) figure 8 $(RUNS)/paper-fig7.h5 -o $(FIGS)/fig8.png
	$(AUXBEAR) basin $(RUNS)/map-beta-v.h5 -o $(FIGS)/map-beta-v.png
	$(AUXBEAR) basin $(RUNS)/map-beta-v.h5 --metric rub_end_time -o $(FIGS)/map-beta-v-rub-end.png
	$(AUXBEAR) report $(RUNS)/branch-w_I.h5 -o $(FIGS)
	$(AUXBEAR) report $(RUNS)/branch-speed.h5 -o $(FIGS)
	$(AUXBEAR) report $(RUNS)/branch-eccentricity.h5 -o $(FIGS)
	$(AUXBEAR) report $(RUNS)/branch-damping.h5 -o $(FIGS)
	$(AUXBEAR) orbit studies/orbit-scan.yaml --all
	$(AUXBEAR) basin $(RUNS)/map-damping-beta.h5 -o $(FIGS)/map-damping-beta.png
	$(AUXBEAR) basin $(RUNS)/map-phase.h5 -o $(FIGS)/fig7-phase-map.png
	$(AUXBEAR) figure forces $(RUNS)/control-laws.h5 -o $(FIGS)/control-laws.png
	$(AUXBEAR) report $(RUNS)/control-supervisor.h5 -o $(FIGS)
	$(AUXBEAR) basin $(RUNS)/map-supervisor-amp-phase.h5 -o $(FIGS)/map-supervisor-amp-phase.png
	$(AUXBEAR) basin $(RUNS)/map-supervisor-modes.h5 -o $(FIGS)/map-supervisor-modes.png
	$(AUXBEAR) basin $(RUNS)/map-supervisor-phase-error.h5 -o $(FIGS)/map-supervisor-phase-error.png
	$(AUXBEAR) figure drop $(RUNS)/drop.h5 -o $(FIGS)/drop.png
	$(AUXBEAR) figure drop $(RUNS)/drop-to-rest.h5 -o $(FIGS)/drop-to-rest.png
	$(AUXBEAR) figure drop $(RUNS)/drop-sequence.h5 -o $(FIGS)/drop-sequence.png
	$(AUXBEAR) figure drop $(RUNS)/flywheel-coast.h5 -o $(FIGS)/flywheel-coast.png
	$(AUXBEAR) show $(RUNS)/drop-sequence.h5
	$(AUXBEAR) show $(RUNS)/flywheel-coast.h5
	$(AUXBEAR) basin $(RUNS)/map-drop-to-rest.h5 --metric AB.peak_temperature_inner_race -o $(FIGS)/map-drop-to-rest-temperature.png
	$(AUXBEAR) basin $(RUNS)/map-drop-to-rest.h5 --metric rundown_time -o $(FIGS)/map-drop-to-rest-time.png
	$(AUXBEAR) basin $(RUNS)/map-drop-to-rest.h5 -o $(FIGS)/map-drop-to-rest.png
	$(AUXBEAR) basin $(RUNS)/map-drop-speed-friction.h5 -o $(FIGS)/map-drop-speed-friction.png
	$(AUXBEAR) basin $(RUNS)/map-drop-damping-friction.h5 -o $(FIGS)/map-drop-damping-friction.png
	$(AUXBEAR) basin $(RUNS)/map-drop-race.h5 -o $(FIGS)/map-drop-race.png
	$(AUXBEAR) show $(RUNS)/drop.h5
	$(AUXBEAR) basin $(RUNS)/mc-beta-v.h5 -o $(FIGS)/mc-beta-v.png
	$(AUXBEAR) basin $(RUNS)/mc-shock.h5 -o $(FIGS)/mc-shock.png
	$(AUXBEAR) basin $(RUNS)/mc-shock-supervisor.h5 -o $(FIGS)/mc-shock-supervisor.png
	$(AUXBEAR) basin $(RUNS)/mc-damping.h5 -o $(FIGS)/mc-damping.png
	$(AUXBEAR) basin $(RUNS)/map-shock.h5 -o $(FIGS)/map-shock.png
	$(AUXBEAR) basin $(RUNS)/map-beta-v-200.h5 -o $(FIGS)/map-beta-v-200.png
	$(AUXBEAR) show $(RUNS)/mc-beta-v.h5
	$(AUXBEAR) show $(RUNS)/mc-shock.h5
	$(AUXBEAR) show $(RUNS)/mc-shock-supervisor.h5
	$(AUXBEAR) show $(RUNS)/mc-damping.h5
	$(AUXBEAR) structure $(RUNS)/map-beta-v-200.h5
	$(AUXBEAR) structure $(RUNS)/map-beta-v-200.h5 --layer destination
	$(AUXBEAR) structure $(RUNS)/map-shock.h5
	$(AUXBEAR) report $(RUNS)/map-beta-v.h5 --html -j 2 -o $(FIGS)/map-beta-v.html
	$(AUXBEAR) report $(RUNS)/control-laws.h5 --html -o $(FIGS)/control-laws.html
	$(AUXBEAR) report $(RUNS)/orbit-fig4.h5 --html -o $(FIGS)/orbit-fig4.html
	$(AUXBEAR) show $(RUNS)/paper-fig3.h5
	$(AUXBEAR) show $(RUNS)/paper-fig4.h5
	$(AUXBEAR) show $(RUNS)/paper-fig6.h5
	$(AUXBEAR) show $(RUNS)/paper-fig7.h5
	$(AUXBEAR) show $(RUNS)/control-laws.h5
	$(AUXBEAR) show $(RUNS)/control-supervisor.h5
	$(AUXBEAR) modes studies/systems/rigid-two-bearing.yaml --speed-range 0:2000:41 --plot $(FIGS)/campbell-rigid.png > /dev/null
	$(AUXBEAR) modes studies/systems/flexible-shaft.yaml --speed-range 0:2000:41 --plot $(FIGS)/campbell-flexible.png > /dev/null
	$(AUXBEAR) figure forces $(RUNS)/rigid-conical.h5 -o $(FIGS)/rigid-conical.png
	$(AUXBEAR) figure forces $(RUNS)/flexible-shaft.h5 -o $(FIGS)/flexible-shaft.png
	$(AUXBEAR) basin $(RUNS)/map-rigid-beta-v.h5 -o $(FIGS)/map-rigid-beta-v.png
	$(AUXBEAR) basin $(RUNS)/map-rigid-recovery.h5 -o $(FIGS)/map-rigid-recovery.png
	$(AUXBEAR) basin $(RUNS)/map-rigid-recovery-both.h5 -o $(FIGS)/map-rigid-recovery-both.png
	$(AUXBEAR) basin $(RUNS)/map-flexible-beta-v.h5 -o $(FIGS)/map-flexible-beta-v.png
	$(AUXBEAR) basin $(RUNS)/map-flexible-beta-v-cylindrical.h5 -o $(FIGS)/map-flexible-beta-v-cylindrical.png
	$(AUXBEAR) basin $(RUNS)/mc-rigid-shock.h5 -o $(FIGS)/mc-rigid-shock.png
	$(AUXBEAR) figure forces $(RUNS)/flexible-drop.h5 -o $(FIGS)/flexible-drop.png
	$(AUXBEAR) basin $(RUNS)/mc-rigid-shock-supervisor.h5 -o $(FIGS)/mc-rigid-shock-supervisor.png
	$(AUXBEAR) show $(RUNS)/rigid-conical.h5
	$(AUXBEAR) show $(RUNS)/rigid-supervised.h5
	$(AUXBEAR) show $(RUNS)/rigid-drop.h5
	$(AUXBEAR) figure forces $(RUNS)/rigid-drop.h5 -o $(FIGS)/rigid-drop.png
	$(AUXBEAR) figure forces $(RUNS)/rigid-supervised.h5 -o $(FIGS)/rigid-supervised.png
	$(AUXBEAR) show $(RUNS)/flexible-shaft.h5

test: $(STAMP)
	$(BIN)/pytest -q

test-fast: $(STAMP)
	$(BIN)/pytest -q -m "not slow"

# The fuzzers' long profile (make test runs the fast one): hostile studies and arguments at
# the front door, damaged results files at the back.
fuzz: $(STAMP)
	HYPOTHESIS_PROFILE=long AUXBEAR_FUZZ=long $(BIN)/pytest -q -p no:cacheprovider tests/test_fuzz_front_door.py tests/test_fuzz_results.py

lint: $(STAMP)
	$(BIN)/ruff check auxbear tests
	$(BIN)/ruff format --check auxbear tests

bench: $(STAMP)
	$(BIN)/pip install --quiet -e '.[bench]'
	$(BIN)/python -m benchmarks --what $(or $(WHAT),all)

clean:
	rm -rf $(RUNS) .pytest_cache

# An extra's tools (docs, dist), installed alone from its requirements in pyproject.toml,
# leaving the package's own install, $(STAMP)'s, as it is.
$(VENV)/.installed-%: pyproject.toml | $(STAMP)
	$(BIN)/python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['$*']))" > $(VENV)/$*-requirements.txt
	$(BIN)/pip install --quiet -r $(VENV)/$*-requirements.txt
	touch $@

# make docs: the documentation site, docs/_build/html/index.html. Sphinx with warnings as
# errors and nitpicky references; the gallery's examples run and assert their own results.
.PHONY: docs dist wheel-check

docs: $(VENV)/.installed-docs
	$(BIN)/sphinx-build -W --keep-going -n -b html docs docs/_build/html

# make dist: the wheel and sdist in dist/, checked by twine. make wheel-check: that wheel
# installed in a fresh venv outside the checkout, run from an empty folder (.ci/wheel-check).
dist: $(VENV)/.installed-dist
	rm -rf dist
	$(BIN)/python -m build --outdir dist .
	$(BIN)/twine check --strict dist/*

wheel-check: dist
	.ci/wheel-check dist
