! gfortran driver of lode's umat_ (liblode_umat.so), called exactly as Abaqus/Standard or
! MOOSE's AbaqusUMATStress call a UMAT: full argument list, Abaqus component order
! 11, 22, 33, 12, 13, 23, engineering shear strains, column-major DDSDDE.
!
! It drives two paths through a few increments — a drained-triaxial-like compression
! (axial shortening, lateral expansion, volume change) and a simple shear — and checks:
!   * finite stress, PNEWDT untouched on good increments;
!   * DDSDDE against central finite differences of STRESS in DSTRAN (this pins down the
!     column-major storage and the engineering-shear factor of 2);
!   * NTENS = 4 (plane strain) gives the 11, 22, 33, 12 stresses of NTENS = 6;
!   * bad input (NaN strain increment, unknown PROPS layout) is reported through PNEWDT < 1
!     and leaves STRESS untouched, never stops the program.
! Every increment is written to the CSV named by the first argument, so that the ctest
! umat.vs_eval compares the stresses with `lode eval` at the same D and P.
! Exit status 0 when all checks pass, 1 otherwise.
program umat_driver
  use umat_call, only: raw_umat
  implicit none
  integer, parameter :: dp = kind(1.0d0)
  integer, parameter :: nprops = 3
  real(dp) :: props(nprops)
  real(dp), parameter :: bulk = 100.0_dp, p0 = 1.0_dp, dtime = 0.01_dp
  integer :: nfail, unit_out, inc
  character(len=512) :: out_path
  real(dp) :: stress(6), dstran(6), stress4(4), dstran4(4), ddsdde(6, 6), ddsdde4(4, 4)
  real(dp) :: pnewdt, nan_value, saved(6)

  nfail = 0
  if (command_argument_count() < 1) then
    write (*, '(a)') 'usage: lode_umat_driver OUT.csv  (model file from $LODE_UMAT_MODEL)'
    stop 2
  end if
  call get_command_argument(1, out_path)
  open (newunit=unit_out, file=trim(out_path), status='replace', action='write')
  write (unit_out, '(a)') 'path,increment,ntens,dtime,D11,D12,D13,D21,D22,D23,D31,D32,D33,'// &
    'P,S11,S22,S33,S12,S13,S23'

  ! PROPS layout 1 (docs/linking.md): layout version, model slot (0 = $LODE_UMAT_MODEL), K.
  props = [1.0_dp, 0.0_dp, bulk]

  ! --- Path 1: triaxial-like compression: axial (33) shortening, lateral expansion at a
  ! quarter of the rate, so the volume shrinks and P grows through K.
  stress = 0.0_dp
  stress(1:3) = -p0
  do inc = 1, 5
    dstran = 0.0_dp
    dstran(1) = 0.25e-3_dp
    dstran(2) = 0.25e-3_dp
    dstran(3) = -1.0e-3_dp
    call increment('txc', inc, 6, stress, dstran, ddsdde)
  end do
  call check_tangent('txc', 6, stress, dstran)

  ! --- Path 2: simple shear gamma_12 (engineering) with a small compaction in 22.
  stress = 0.0_dp
  stress(1:3) = -p0
  do inc = 1, 5
    dstran = 0.0_dp
    dstran(4) = 2.0e-3_dp
    dstran(2) = -1.0e-5_dp
    call increment('shear', inc, 6, stress, dstran, ddsdde)
  end do
  call check_tangent('shear', 6, stress, dstran)

  ! --- Plane strain (NTENS = 4) must agree with the 3D call on a plane path.
  stress = 0.0_dp
  stress(1:3) = -p0
  stress4 = stress(1:4)
  dstran = 0.0_dp
  dstran(1) = 0.4e-3_dp
  dstran(2) = -0.6e-3_dp
  dstran(4) = 1.5e-3_dp
  dstran4 = dstran(1:4)
  call increment('plane6', 1, 6, stress, dstran, ddsdde)
  call increment('plane4', 1, 4, stress4, dstran4, ddsdde4)
  if (maxval(abs(stress4 - stress(1:4))) > 1.0e-12_dp*maxval(abs(stress))) then
    write (*, '(a, 4es14.6, a, 4es14.6)') 'FAIL ntens4 stress ', stress4, ' vs ntens6 ', stress(1:4)
    nfail = nfail + 1
  end if
  if (maxval(abs(ddsdde4 - ddsdde(1:4, 1:4))) > 1.0e-9_dp*maxval(abs(ddsdde))) then
    write (*, '(a)') 'FAIL ntens4 DDSDDE differs from the 4x4 block of ntens6'
    nfail = nfail + 1
  end if
  call check_tangent('plane4', 4, stress4, dstran4)

  ! --- Failures go through PNEWDT; STRESS is left as it came in.
  nan_value = ieee_nan()
  stress = 0.0_dp
  stress(1:3) = -p0
  saved = stress
  dstran = 0.0_dp
  dstran(1) = nan_value
  call raw_umat(6, stress, dstran, ddsdde, dtime, props, pnewdt)
  if (.not. (pnewdt < 1.0_dp) .or. any(stress /= saved)) then
    write (*, '(a, es12.4)') 'FAIL NaN strain increment not reported: PNEWDT = ', pnewdt
    nfail = nfail + 1
  end if
  props(1) = 99.0_dp
  dstran = 0.0_dp
  dstran(4) = 1.0e-3_dp
  call raw_umat(6, stress, dstran, ddsdde, dtime, props, pnewdt)
  if (.not. (pnewdt < 1.0_dp) .or. any(stress /= saved)) then
    write (*, '(a, es12.4)') 'FAIL unknown PROPS layout not reported: PNEWDT = ', pnewdt
    nfail = nfail + 1
  end if
  props(1) = 1.0_dp

  close (unit_out)
  if (nfail > 0) then
    write (*, '(i0, a)') nfail, ' check(s) failed'
    call exit(1)
  end if
  write (*, '(a)') 'umat_driver: all checks passed'

contains

  ! One increment: call umat_, check it, append a CSV row with D = dstran/dtime (tensor form,
  ! row-major, shear halved from engineering) and the end-of-increment P and stress.
  subroutine increment(path, inc_no, ntens, s, de, c)
    character(len=*), intent(in) :: path
    integer, intent(in) :: inc_no, ntens
    real(dp), intent(inout) :: s(ntens)
    real(dp), intent(in) :: de(ntens)
    real(dp), intent(out) :: c(ntens, ntens)
    real(dp) :: pn, dmat(3, 3), s6(6)
    integer :: i, j
    call raw_umat(ntens, s, de, c, dtime, props, pn)
    if (pn /= 1.0_dp .or. any(s /= s)) then
      write (*, '(3a, i0, a, es12.4)') 'FAIL ', path, ' increment ', inc_no, ': PNEWDT = ', pn
      nfail = nfail + 1
    end if
    dmat = 0.0_dp
    dmat(1, 1) = de(1)
    dmat(2, 2) = de(2)
    dmat(3, 3) = de(3)
    dmat(1, 2) = 0.5_dp*de(4)
    if (ntens == 6) then
      dmat(1, 3) = 0.5_dp*de(5)
      dmat(2, 3) = 0.5_dp*de(6)
    end if
    dmat(2, 1) = dmat(1, 2)
    dmat(3, 1) = dmat(1, 3)
    dmat(3, 2) = dmat(2, 3)
    dmat = dmat/dtime
    s6 = 0.0_dp
    s6(1:ntens) = s
    write (unit_out, '(a, ",", i0, ",", i0, 17(",", es24.16))') path, inc_no, ntens, dtime, &
      ((dmat(i, j), j=1, 3), i=1, 3), -(s6(1) + s6(2) + s6(3))/3.0_dp, s6
  end subroutine increment

  ! DDSDDE(:, j) against central differences of STRESS in DSTRAN(j), from the same start state.
  subroutine check_tangent(path, ntens, s_end, de)
    character(len=*), intent(in) :: path
    integer, intent(in) :: ntens
    real(dp), intent(in) :: s_end(ntens), de(ntens)
    real(dp) :: s0(ntens), sp(ntens), sm(ntens), dp_(ntens), c(ntens, ntens), cd(ntens, ntens)
    real(dp) :: fd(ntens), h, pn, err, scale
    integer :: j
    ! Start from the path's last stress (the stress enters only through its pressure).
    s0 = s_end
    sp = s0
    call raw_umat(ntens, sp, de, c, dtime, props, pn)
    scale = maxval(abs(c))
    err = 0.0_dp
    do j = 1, ntens
      h = 1.0e-7_dp
      dp_ = de
      dp_(j) = dp_(j) + h
      sp = s0
      call raw_umat(ntens, sp, dp_, cd, dtime, props, pn)
      dp_ = de
      dp_(j) = dp_(j) - h
      sm = s0
      call raw_umat(ntens, sm, dp_, cd, dtime, props, pn)
      fd = (sp - sm)/(2.0_dp*h)
      err = max(err, maxval(abs(fd - c(:, j))))
    end do
    if (err > 1.0e-5_dp*scale) then
      write (*, '(3a, es12.4, a, es12.4)') 'FAIL ', path, ' DDSDDE vs finite differences: ', &
        err, ' of ', scale
      nfail = nfail + 1
    else
      write (*, '(3a, es10.2)') 'ok   ', path, ' DDSDDE vs finite differences, rel. err ', &
        err/scale
    end if
  end subroutine check_tangent

  function ieee_nan() result(x)
    use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
    real(dp) :: x
    x = ieee_value(x, ieee_quiet_nan)
  end function ieee_nan

end program umat_driver
