# A single-node Slurm cluster on this machine, for the tests and for trying the nightly batch
# (included by the top-level Makefile; pipeline/slurm/local.sh, docs/batch.md):
#
#   make slurm-local [SLURM_LOCAL_DIR=/tmp/hybridmap-slurm] [SLURM_LOCAL_PORT=6817]
#                    [SLURM_LOCAL_ACCOUNTING=1]   (slurmdbd + MariaDB: sacct works)
#   make slurm-stop  [SLURM_LOCAL_DIR=...]
#
# then `export SLURM_CONF=$(SLURM_LOCAL_DIR)/slurm.conf` and
# `make nightly INBOX=... OUT=... SCHEDULER=slurm`.

SLURM_MK_DIR := $(dir $(lastword $(MAKEFILE_LIST)))
SLURM_LOCAL_DIR ?= /tmp/hybridmap-slurm
SLURM_LOCAL_PORT ?= 6817

.PHONY: slurm-local slurm-stop
slurm-local:
	@bash $(SLURM_MK_DIR)slurm/local.sh start $(SLURM_LOCAL_DIR) $(SLURM_LOCAL_PORT) \
	  $(if $(filter 1,$(SLURM_LOCAL_ACCOUNTING)),accounting)

slurm-stop:
	@bash $(SLURM_MK_DIR)slurm/local.sh stop $(SLURM_LOCAL_DIR)
