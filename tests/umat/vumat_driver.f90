! gfortran driver of lode's vumat_ (liblode_umat.so), called as Abaqus/Explicit calls a VUMAT:
! full argument list, (nblock, ncomp) arrays, components 11, 22, 33, 12, 23, 31 with TENSOR
! shear strains. Each point's new stress is compared with umat_ (components 11, 22, 33, 12,
! 13, 23, ENGINEERING shears) given the same increment: this pins down both libraries' orders
! and shear factors from Fortran. Exit status 0 when all checks pass.
program vumat_driver
  use umat_call, only: raw_umat
  implicit none
  integer, parameter :: dp = kind(1.0d0)
  integer, parameter :: nblock = 3, ndir = 3, nshr = 3, nstatev = 2, nfieldv = 1, nprops = 3
  real(dp), parameter :: dt = 0.01_dp, bulk = 100.0_dp
  real(dp) :: props(nprops), density(nblock), coord_mp(nblock, 3), char_length(nblock)
  real(dp) :: strain_inc(nblock, 6), rel_spin_inc(nblock, 3), temp_old(nblock), temp_new(nblock)
  real(dp) :: stretch_old(nblock, 6), stretch_new(nblock, 6), defgrad_old(nblock, 9)
  real(dp) :: defgrad_new(nblock, 9), field_old(nblock, nfieldv), field_new(nblock, nfieldv)
  real(dp) :: stress_old(nblock, 6), stress_new(nblock, 6), state_old(nblock, nstatev)
  real(dp) :: state_new(nblock, nstatev), e_in_old(nblock), e_in_new(nblock)
  real(dp) :: e_inel_old(nblock), e_inel_new(nblock), step_time, total_time
  real(dp) :: s_umat(6), de_umat(6), c_umat(6, 6), pnewdt
  integer :: lanneal, k, nfail
  character(len=80) :: cmname
  ! umat order 11 22 33 12 13 23 <- vumat component
  integer, parameter :: to_umat(6) = [1, 2, 3, 4, 6, 5]

  nfail = 0
  props = [1.0_dp, 0.0_dp, bulk]
  density = 1.0_dp
  coord_mp = 0.0_dp
  char_length = 1.0_dp
  rel_spin_inc = 0.0_dp
  temp_old = 0.0_dp
  temp_new = 0.0_dp
  stretch_old = 0.0_dp
  stretch_new = 0.0_dp
  defgrad_old = 0.0_dp
  defgrad_new = 0.0_dp
  field_old = 0.0_dp
  field_new = 0.0_dp
  state_old = 0.0_dp
  e_in_old = 0.0_dp
  e_inel_old = 0.0_dp
  cmname = 'LODE-GRANULAR'
  lanneal = 0
  step_time = 0.5_dp
  total_time = 0.5_dp
  ! point 1: every shear component, unequal; point 2: compression with shear; point 3: at rest
  strain_inc = 0.0_dp
  strain_inc(1, :) = [1.0e-4_dp, -2.0e-4_dp, 0.5e-4_dp, 3.0e-4_dp, -1.0e-4_dp, 2.0e-4_dp]
  strain_inc(2, :) = [-3.0e-4_dp, 1.0e-4_dp, 1.0e-4_dp, 0.0_dp, 2.5e-4_dp, 0.0_dp]
  stress_old = 0.0_dp
  do k = 1, nblock
    stress_old(k, 1:3) = -1.0_dp - 0.25_dp*k
  end do
  stress_new = -99.0_dp
  call vumat(nblock, ndir, nshr, nstatev, nfieldv, nprops, lanneal, step_time, total_time, dt, &
             cmname, coord_mp, char_length, props, density, strain_inc, rel_spin_inc, temp_old, &
             stretch_old, defgrad_old, field_old, stress_old, state_old, e_in_old, e_inel_old, &
             temp_new, stretch_new, defgrad_new, field_new, stress_new, state_new, e_in_new, &
             e_inel_new)

  do k = 1, nblock
    ! the same increment for umat_: engineering shears, its own order
    de_umat(1:3) = strain_inc(k, 1:3)
    de_umat(4) = 2.0_dp*strain_inc(k, 4)  ! 12
    de_umat(5) = 2.0_dp*strain_inc(k, 6)  ! 13 = vumat's 31
    de_umat(6) = 2.0_dp*strain_inc(k, 5)  ! 23
    s_umat = [stress_old(k, 1), stress_old(k, 2), stress_old(k, 3), stress_old(k, 4), &
              stress_old(k, 6), stress_old(k, 5)]
    call raw_umat(6, s_umat, de_umat, c_umat, dt, props, pnewdt)
    if (any(abs(stress_new(k, :) - s_umat(to_umat)) > 1.0e-12_dp*(1.0_dp + abs(s_umat(to_umat))))) then
      write (*, '(a, i0, a, 6es14.6, a, 6es14.6)') 'FAIL point ', k, ': vumat ', stress_new(k, :), &
        ' umat ', s_umat(to_umat)
      nfail = nfail + 1
    end if
    if (nint(state_new(k, 1)) < 0) then
      write (*, '(a, i0)') 'FAIL status of point ', k
      nfail = nfail + 1
    end if
  end do
  if (.not. (stress_new(1, 4) > 0.0_dp .and. stress_new(1, 5) < 0.0_dp .and. &
             stress_new(1, 6) > 0.0_dp)) then
    write (*, '(a)') 'FAIL shear stresses of point 1 must follow its shear strain increments'
    nfail = nfail + 1
  end if
  if (nint(state_new(3, 1)) /= 1) then
    write (*, '(a)') 'FAIL point 3 (no strain increment) must be at rest (status 1)'
    nfail = nfail + 1
  end if
  if (nfail > 0) call exit(1)
  write (*, '(a)') 'vumat_driver: all checks passed'

end program vumat_driver
