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
# Paths with spaces are not supported (Make's limitation).

HM ?= $(HYBRIDMAP)
# Idle OpenMP threads sleep instead of spinning: sessions of a nightly batch share the cores,
# and a spinning barrier then burns the time another stage needs (libgomp reads this before
# main, so it has to be the environment).
export OMP_WAIT_POLICY ?= PASSIVE
ALL_STAGES := ingest calibrate coarse plan fine register metrics export report
STAGES ?= $(ALL_STAGES)
HM_CONFIG_ARGS = $(if $(CONFIG),--config $(abspath $(CONFIG))) $(foreach s,$(SET),--set $(s))

.DELETE_ON_ERROR:
.PHONY: run configs FORCE
FORCE:
HM_CONFIG_REFRESH ?= FORCE

ifneq ($(WORK),)
run: $(foreach s,$(STAGES),$(WORK)/$(s)/manifest.json)
configs: $(foreach s,$(STAGES),$(WORK)/.config/$(s).yaml)

$(WORK)/.config/%.yaml: $(HM_CONFIG_REFRESH) | $(HM)
	@mkdir -p $(dir $@)
	@$(HM) config $* $(HM_CONFIG_ARGS) --out $@

SESSION_FILES = $(if $(SESSION),$(shell find $(SESSION) \( -type f -o -type l \) 2>/dev/null | sort))

$(WORK)/ingest/manifest.json: $(WORK)/.config/ingest.yaml $(SESSION_FILES) | $(HM)
	@test -n "$(SESSION)" || { echo "make run: SESSION=<raw session folder> is required"; exit 2; }
	$(HM) ingest --session $(SESSION) --work $(WORK) $(HM_CONFIG_ARGS)
# export colours the fine map when fine is in the chain, else the coarse map.
$(WORK)/export/manifest.json: $(WORK)/.config/export.yaml $(WORK)/ingest/manifest.json \
    $(WORK)/calibrate/manifest.json $(WORK)/coarse/manifest.json \
    $(foreach s,$(filter fine,$(ALL_STAGES)),$(WORK)/$(s)/manifest.json) | $(HM)
	$(HM) export --work $(WORK) $(HM_CONFIG_ARGS)


$(WORK)/calibrate/manifest.json: $(WORK)/.config/calibrate.yaml $(WORK)/ingest/manifest.json | $(HM)
	$(HM) calibrate --work $(WORK) $(HM_CONFIG_ARGS)

$(WORK)/coarse/manifest.json: $(WORK)/.config/coarse.yaml $(WORK)/ingest/manifest.json | $(HM)
	$(HM) coarse --work $(WORK) $(HM_CONFIG_ARGS)

$(WORK)/fine/manifest.json: $(WORK)/.config/fine.yaml $(WORK)/ingest/manifest.json \
    $(WORK)/coarse/manifest.json | $(HM)
	$(HM) fine --work $(WORK) $(HM_CONFIG_ARGS)
# plan reads the coarse map and trajectory (and W/ingest/session.yaml through coarse's inputs).
$(WORK)/plan/manifest.json: $(WORK)/.config/plan.yaml $(WORK)/coarse/manifest.json | $(HM)
	$(HM) plan --work $(WORK) $(HM_CONFIG_ARGS)

# register aligns the best map there is (fine, else coarse; register.map_path overrides) to the
# TLS scans; metrics measures the maps against the registered TLS. Their maps come from coarse
# and fine, whose rules add the manifests as prerequisites once those stages are in the chain.
MAP_MANIFESTS = $(foreach s,$(filter coarse fine,$(ALL_STAGES)),$(WORK)/$(s)/manifest.json)

$(WORK)/register/manifest.json: $(WORK)/.config/register.yaml $(WORK)/ingest/manifest.json \
    $(MAP_MANIFESTS) | $(HM)
	$(HM) register --work $(WORK) $(HM_CONFIG_ARGS)

$(WORK)/metrics/manifest.json: $(WORK)/.config/metrics.yaml $(WORK)/register/manifest.json \
    $(MAP_MANIFESTS) $(foreach s,$(filter calibrate,$(ALL_STAGES)),$(WORK)/$(s)/manifest.json) | $(HM)
	$(HM) metrics --work $(WORK) $(HM_CONFIG_ARGS)

# The report reads the manifests of the stages of this run (STAGES; all of them by default).
$(WORK)/report/manifest.json: $(WORK)/.config/report.yaml \
    $(foreach s,$(filter-out report,$(STAGES)),$(WORK)/$(s)/manifest.json) | $(HM)
	$(HM) report --work $(WORK) $(HM_CONFIG_ARGS)
	@echo "report: $(abspath $(WORK))/report/index.html"
else
run:
	@echo "usage: make run SESSION=<raw session folder> WORK=<work dir> [STAGES=...] [CONFIG=...] [SET=...]"; exit 2
endif
