# Sourced by the scripts that read a one-commit run's GIME libraries (sar_long.sh, ts_long.sh, ts_long_restart.sh,
# sar_probe.sh):
#   committed_libraries C   -> exit status 0 when runs/reproduce-C/skills/gime/seed<k>/library, k = 0-9, hold the
# weights committed in docs/data/reproduce-C/skills/gime/seed<k>/library.sha256 (a records-only unpack restores the
# manifest, not the weights; phase 1 differs between CPUs, so other libraries cannot stand in); else a line on
# stderr naming the first seed that does not.
committed_libraries() {
  local C=$1 k want have L=/work/main/runs/reproduce-$1/skills/gime D=/work/main/docs/data/reproduce-$1
  for k in $(seq 0 9); do
    want=$(cut -d' ' -f1 "$D/skills/gime/seed$k/library.sha256" 2>/dev/null || true)
    have=$(sha256sum "$L/seed$k/library/skills.safetensors" 2>/dev/null | cut -d' ' -f1 || true)
    if [ -z "$want" ] || [ "$want" != "$have" ]; then
      echo "the GIME library of seed $k is not here as committed ($L/seed$k/library): $C's one-commit run" \
        "trains them, on this machine (docs/data/reproduce_restart.sh $C)" >&2
      return 2
    fi
  done
}
