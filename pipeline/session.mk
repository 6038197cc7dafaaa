# The stage chain of one session as Make rules (included by the top-level Makefile).
#
#   make run SESSION=<raw session folder> WORK=<work dir> [STAGES="ingest ..."]
#            [CONFIG=<config.yaml>] [SET="stage.key=value ..."]
# (in a chain, qualify --set keys with their stage: an unqualified key is an error for every
# stage whose section lacks it)
#
# One rule per stage; its target is W/<stage>/manifest.json, which a stage writes last and only
# on success. A stage reruns when one of its inputs changes, or when its own resolved config
# changes: W/.config/<stage>.yaml is rewritten by `hybridmap config` on every make run but only
# when its content differs, so its timestamp moves only on a real change. The binary is an
# order-only prerequisite: rebuilding hybridmap does not rerun finished stages.
# `make configs` refreshes W/.config/ alone; after it, `make -q run HM_CONFIG_REFRESH=` asks
# whether any stage would run (exit 0: the session is done; the Slurm submitter's check).
# SESSION and WORK may contain spaces (targets escape them, recipes quote them); not single
# quotes. HM and CONFIG may contain neither.

HM ?= $(HYBRIDMAP)
# Idle OpenMP threads sleep instead of spinning: sessions of a nightly batch share the cores,
# and a spinning barrier then burns the time another stage needs (libgomp reads this before
# main, so it has to be the environment).
export OMP_WAIT_POLICY ?= PASSIVE
ALL_STAGES := ingest calibrate coarse plan fine register metrics export report
STAGES ?= $(ALL_STAGES)
HM_CONFIG_ARGS = $(if $(CONFIG),--config $(abspath $(CONFIG))) $(foreach s,$(SET),--set $(s))

# HM_W: $(WORK) with its spaces escaped, for target and prerequisite names (recipes quote
# '$(WORK)' instead).
hm_empty :=
hm_space := $(hm_empty) $(hm_empty)
HM_W := $(subst $(hm_space),\$(hm_space),$(WORK))

.DELETE_ON_ERROR:
.PHONY: run configs FORCE
FORCE:
HM_CONFIG_REFRESH ?= FORCE

ifneq ($(WORK),)
run: $(foreach s,$(STAGES),$(HM_W)/$(s)/manifest.json)
configs: $(foreach s,$(STAGES),$(HM_W)/.config/$(s).yaml)

$(HM_W)/.config/%.yaml: $(HM_CONFIG_REFRESH) | $(HM)
	@mkdir -p '$(WORK)/.config'
	@$(HM) config $* $(HM_CONFIG_ARGS) --out '$@'

SESSION_FILES = $(if $(SESSION),$(shell find '$(SESSION)' \( -type f -o -type l \) 2>/dev/null | \
  sort | sed 's/ /\\ /g'))

$(HM_W)/ingest/manifest.json: $(HM_W)/.config/ingest.yaml $(SESSION_FILES) | $(HM)
	@test -n "$(SESSION)" || { echo "make run: SESSION=<raw session folder> is required"; exit 2; }
	$(HM) ingest --session '$(SESSION)' --work '$(WORK)' $(HM_CONFIG_ARGS)

$(HM_W)/calibrate/manifest.json: $(HM_W)/.config/calibrate.yaml $(HM_W)/ingest/manifest.json | $(HM)
	$(HM) calibrate --work '$(WORK)' $(HM_CONFIG_ARGS)

$(HM_W)/coarse/manifest.json: $(HM_W)/.config/coarse.yaml $(HM_W)/ingest/manifest.json | $(HM)
	$(HM) coarse --work '$(WORK)' $(HM_CONFIG_ARGS)

# plan reads the coarse map and trajectory (and W/ingest/session.yaml through coarse's inputs).
$(HM_W)/plan/manifest.json: $(HM_W)/.config/plan.yaml $(HM_W)/coarse/manifest.json | $(HM)
	$(HM) plan --work '$(WORK)' $(HM_CONFIG_ARGS)

$(HM_W)/fine/manifest.json: $(HM_W)/.config/fine.yaml $(HM_W)/ingest/manifest.json \
    $(HM_W)/coarse/manifest.json | $(HM)
	$(HM) fine --work '$(WORK)' $(HM_CONFIG_ARGS)

# register aligns the best map there is (fine, else coarse; register.map_path overrides) to the
# TLS scans; metrics measures the maps against the registered TLS.
MAP_MANIFESTS = $(HM_W)/coarse/manifest.json $(HM_W)/fine/manifest.json

$(HM_W)/register/manifest.json: $(HM_W)/.config/register.yaml $(HM_W)/ingest/manifest.json \
    $(MAP_MANIFESTS) | $(HM)
	$(HM) register --work '$(WORK)' $(HM_CONFIG_ARGS)

$(HM_W)/metrics/manifest.json: $(HM_W)/.config/metrics.yaml $(HM_W)/register/manifest.json \
    $(MAP_MANIFESTS) $(HM_W)/calibrate/manifest.json | $(HM)
	$(HM) metrics --work '$(WORK)' $(HM_CONFIG_ARGS)

# export colours the fine map (W/fine/), so it runs after fine.
$(HM_W)/export/manifest.json: $(HM_W)/.config/export.yaml $(HM_W)/ingest/manifest.json \
    $(HM_W)/calibrate/manifest.json $(HM_W)/coarse/manifest.json $(HM_W)/fine/manifest.json | $(HM)
	$(HM) export --work '$(WORK)' $(HM_CONFIG_ARGS)

# The report reads the manifests of the stages of this run (STAGES; all of them by default).
$(HM_W)/report/manifest.json: $(HM_W)/.config/report.yaml \
    $(foreach s,$(filter-out report,$(STAGES)),$(HM_W)/$(s)/manifest.json) | $(HM)
	$(HM) report --work '$(WORK)' $(HM_CONFIG_ARGS)
	@echo "report: $$(cd '$(WORK)' && pwd)/report/index.html"
else
run:
	@echo "usage: make run SESSION=<raw session folder> WORK=<work dir> [STAGES=...] [CONFIG=...] [SET=...]"; exit 2
endif
