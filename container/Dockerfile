# The project's environment for machines with Docker: Debian 13 (trixie) with exactly the packages
# listed in debian-packages.txt (the same list container/run builds its rootfs from).
#   docker build -t softshell -f container/Dockerfile container
#   docker run --rm -v "$PWD:$PWD" -w "$PWD" softshell make test
FROM debian:trixie
COPY debian-packages.txt /tmp/debian-packages.txt
RUN apt-get update \
 && sed -e 's/#.*//' -e 's/[[:space:]]//g' /tmp/debian-packages.txt | grep -v '^$' \
    | xargs env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* \
 && python3 -c "import dolfinx, dolfinx_mpc, adios4dolfinx, slepc4py, gmsh, pyvista, imageio, hypothesis"
ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,sm \
    OMP_NUM_THREADS=1 LANG=C.UTF-8
