#!/bin/sh
# The sed script that makes workflows/paper-biaxial/paper.yaml into one of the couple benchmarks'
# scenes (bench/couple/secant_tangent.sh, reuse.sh):
#   2x4-5pct    the 2 x 4 Q8 mesh (32 REVs), the weak element in cell (0, 1), to 5 % in 50
#               increments;
#   paper-2pct  the paper's own mesh to 2 % in 20 increments;
#   paper       the whole paper case (nothing changed).
#
#   edit=$(sh bench/couple/paper_scene_edit.sh SCENE CALLER)  # (an unknown SCENE: exit 2)
#   sed -e "$edit" ... paper.yaml
set -eu
case $1 in
  2x4-5pct) echo 's/^geometry: .*/geometry: {width: 0.05, height: 0.1, nx: 2, ny: 4}/
s/^loading: .*/loading: {axial_strain: 0.05, increments: 50}/
s/^imperfection: .*/imperfection: {cells: [[0, 1]], p_star: 0.5}/' ;;
  paper-2pct) echo 's/^loading: .*/loading: {axial_strain: 0.02, increments: 20}/' ;;
  paper) echo '' ;;
  *) echo "${2:-paper_scene_edit.sh}: unknown scene '$1' (known: 2x4-5pct paper-2pct paper)" >&2; exit 2 ;;
esac
