# Shared part of the LAMMPS side-by-side scripts (bench/lammps_compare.sh,
# bench/lammps_longrun.sh); POSIX sh, sourced with `. bench/lammps_common.sh` after setting
# BENCH_DIR to the folder of this file.
#   lammps_setup        installs Debian's lammps if `lmp` is missing; sets ANCHOR (the decks of
#                       ../shared/anchors/lammps); writes in.setup, in.write and in.cmp into the
#                       current folder
#   lammps_conf N [S]   writes conf${N}.data (or conf${N}_s${S}.data for in.setup seed S) from
#                       in.setup with -var dens 1 (mu_s 0.1, phi 0.60), unless it exists, and
#                       prints its name
# in.cmp: constant-volume simple shear from a data file with the decks' settings
# (gran/hooke/history 1 1 0.5 0.25 mu 1, dt 0.02, skin 0.25). Variables: data, mode (v: remap v
# with the velocity ramp; x: remap x, velocities as read = peculiar), rate, mu, nsteps, and for
# long runs sample (every K steps, 0 = off) and series (file): the pressure tensor with the
# kinetic part (temp/deform under remap v, plain temp under remap x, where the velocities are
# already peculiar) and the virial-only tensor, xx yy zz xy xz yz, per sample
# (`fix ave/time K 1 K`).

lammps_setup() {
  ANCHOR=$(cd "$BENCH_DIR/../../shared/anchors/lammps" 2>/dev/null && pwd || echo /work/shared/anchors/lammps)
  command -v lmp >/dev/null 2>&1 || { apt-get update && apt-get install -y lammps; }
  cp "$ANCHOR/in.setup" .
  { cat in.setup; echo 'write_data ${conf}'; } > in.write
  cat > in.cmp <<'DECK'
variable mode index v
variable rate index 3e-4
variable mu index 0.1
variable nsteps index 1000
variable sample index 0
variable series index series.txt
units           lj
atom_style      sphere
boundary        p p p
comm_modify     vel yes
newton          off
read_data       ${data}
change_box      all triclinic
pair_style      gran/hooke/history 1.0 1.0 0.5 0.25 ${mu} 1
pair_coeff      * *
neighbor        0.25 bin
neigh_modify    delay 0 every 1 check yes
timestep        0.02
fix             integ all nve/sphere
if "${mode} == v" then &
  "variable vtop equal ${rate}*ly" &
  "velocity all ramp vx 0.0 ${vtop} y 0.0 $(ly) sum yes units box" &
  "fix shear all deform 1 xy erate ${rate} remap v flip yes" &
  "compute tk all temp/deform" &
else &
  "fix shear all deform 1 xy erate ${rate} remap x flip yes" &
  "compute tk all temp"
compute         pk all pressure tk
compute         pv all pressure NULL virial
if "${sample} > 0" then &
  "fix series all ave/time ${sample} 1 ${sample} c_pk[1] c_pk[2] c_pk[3] c_pk[4] c_pk[5] c_pk[6] c_pv[1] c_pv[2] c_pv[3] c_pv[4] c_pv[5] c_pv[6] file ${series} format ' %.17g'"
thermo_style    custom step c_pv[1] c_pv[2] c_pv[3] c_pv[4] c_pv[5] c_pv[6]
thermo_modify   norm no format float %.17g
thermo          ${nsteps}
run             ${nsteps}
DECK
}

lammps_conf() {
  if [ -n "$2" ]; then _conf=conf$1_s$2.data; _seed="-var seed $2"; else _conf=conf$1.data; _seed=; fi
  [ -f "$_conf" ] || lmp -in in.write -var N "$1" -var dens 1 -var conf "$_conf" $_seed \
    -log "log.write.${_conf%.data}" -screen none >&2
  echo "$_conf"
}
