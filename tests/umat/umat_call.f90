! The full Abaqus/Standard UMAT argument list around lode's umat_, for the gfortran test
! drivers (umat_driver.f90, vumat_driver.f90): every argument the law does not read is set to
! a neutral value, rotation and deformation gradients to the identity.
module umat_call
  implicit none
  private
  public :: raw_umat
  integer, parameter :: dp = kind(1.0d0)

contains

  ! One UMAT call: STRESS(ntens) in/out, DSTRAN(ntens) (engineering shears), DDSDDE out, DTIME,
  ! PROPS, PNEWDT out (1 on entry).
  subroutine raw_umat(ntens, s, de, c, dt, pr, pn)
    integer, intent(in) :: ntens
    real(dp), intent(inout) :: s(ntens)
    real(dp), intent(in) :: de(ntens), dt, pr(:)
    real(dp), intent(out) :: c(ntens, ntens), pn
    integer, parameter :: nstatv = 5
    real(dp) :: statev(nstatv), sse, spd, scd, rpl, ddsddt(ntens), drplde(ntens), drpldt
    real(dp) :: stran(ntens), time(2), temp, dtemp, predef(1), dpred(1), coords(3)
    real(dp) :: drot(3, 3), celent, dfgrd0(3, 3), dfgrd1(3, 3)
    integer :: ndi, nshr, nprops, noel, npt, layer, kspt, kstep(4), kinc
    character(len=80) :: cmname
    statev = 0.0_dp
    sse = 0.0_dp
    spd = 0.0_dp
    scd = 0.0_dp
    rpl = 0.0_dp
    ddsddt = 0.0_dp
    drplde = 0.0_dp
    drpldt = 0.0_dp
    stran = 0.0_dp
    time = 0.0_dp
    temp = 0.0_dp
    dtemp = 0.0_dp
    predef = 0.0_dp
    dpred = 0.0_dp
    coords = 0.0_dp
    drot = 0.0_dp
    drot(1, 1) = 1.0_dp
    drot(2, 2) = 1.0_dp
    drot(3, 3) = 1.0_dp
    dfgrd0 = drot
    dfgrd1 = drot
    celent = 1.0_dp
    ndi = 3
    nshr = ntens - 3
    nprops = size(pr)
    noel = 1
    npt = 1
    layer = 1
    kspt = 1
    kstep = 1
    kinc = 1
    cmname = 'LODE-GRANULAR'
    pn = 1.0_dp
    c = -1.0_dp
    call umat(s, statev, c, sse, spd, scd, rpl, ddsddt, drplde, drpldt, stran, de, time, dt, &
              temp, dtemp, predef, dpred, cmname, ndi, nshr, ntens, nstatv, pr, nprops, coords, &
              drot, pn, celent, dfgrd0, dfgrd1, noel, npt, layer, kspt, kstep, kinc)
  end subroutine raw_umat

end module umat_call
