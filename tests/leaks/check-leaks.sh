#!/usr/bin/env bash
# valgrind memcheck over N (default 1000) instantiate / setup / step / serialize / free cycles of
# each FMU (issue 4), FMI 2.0 (host.c, dist/*.fmu) and FMI 3.0 (host3.c, dist/fmi3/*.fmu, issue 13):
# 0 bytes definitely lost and 0 errors, or the script fails.
# usage: tests/leaks/check-leaks.sh [cycles]   (run from anywhere; needs dist/*.fmu: make fmus)
set -euo pipefail
cd "$(dirname "$0")/../.."
cycles=${1:-1000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
gcc -O1 -g -o "$work/host" tests/leaks/host.c -ldl
gcc -O1 -g -o "$work/host3" tests/leaks/host3.c -ldl
guid() { sed -n 's/.*guid="\([^"]*\)".*/\1/p' "modelDescription/$1.xml" | head -1; }
status=0
for fmu in HypersonicVehicle LqrRigid LqrFlexible; do
  unzip -q -o "dist/$fmu.fmu" "binaries/linux64/$fmu.so" -d "$work/$fmu"
  kind=controller; [ "$fmu" = HypersonicVehicle ] && kind=plant
  log="$work/$fmu.valgrind"
  start=$(date +%s)
  if ! valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite --errors-for-leak-kinds=definite \
      --error-exitcode=3 --log-file="$log" "$work/host" "$work/$fmu/binaries/linux64/$fmu.so" "$(guid $fmu)" "$kind" "$cycles"; then
    status=1
  fi
  end=$(date +%s)
  lost=$(grep -o 'definitely lost: [0-9,]* bytes' "$log" || echo "definitely lost: 0 bytes")
  errors=$(grep -o 'ERROR SUMMARY: [0-9,]* errors' "$log")
  echo "$fmu (FMI 2.0): $cycles cycles, $lost, $errors, $((end - start)) s"
done
for fmu in HypersonicVehicle LqrRigid LqrFlexible; do
  unzip -q -o "dist/fmi3/$fmu.fmu" "binaries/x86_64-linux/$fmu.so" -d "$work/fmi3-$fmu"
  kind=controller; [ "$fmu" = HypersonicVehicle ] && kind=plant
  log="$work/$fmu.fmi3.valgrind"
  start=$(date +%s)
  if ! valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite --errors-for-leak-kinds=definite \
      --error-exitcode=3 --log-file="$log" "$work/host3" "$work/fmi3-$fmu/binaries/x86_64-linux/$fmu.so" "$(guid $fmu)" "$kind" "$cycles"; then
    status=1
  fi
  end=$(date +%s)
  lost=$(grep -o 'definitely lost: [0-9,]* bytes' "$log" || echo "definitely lost: 0 bytes")
  errors=$(grep -o 'ERROR SUMMARY: [0-9,]* errors' "$log")
  echo "$fmu (FMI 3.0): $cycles cycles, $lost, $errors, $((end - start)) s"
done
exit $status
