# syntax=docker/dockerfile:1
# The project's environment for machines with Docker or Podman: Debian 13 (trixie) with exactly the
# packages listed in debian-packages.txt, installed with their Recommends — the same list and the
# same apt choice as the root filesystem container/run builds with mmdebstrap (which installs
# Recommends; python3-tk, a Recommends of python3-matplotlib, is there), so the two are one
# environment. container/run builds and runs this image by itself (CONTAINER=docker); by hand:
#
#   docker build -t softshell -f container/Dockerfile container
#   docker volume create softshell-cache
#   docker run --rm -it --user "$(id -u):$(id -g)" -v "$PWD:/work" -v softshell-cache:/home/softshell/.cache \
#       softshell make test
#
# The named volume keeps FFCx's compiled forms (~/.cache/fenics) and the peer's pip cache between
# runs (`--rm` would otherwise throw them away and every run would recompile every form).
FROM debian:trixie

COPY debian-packages.txt /tmp/debian-packages.txt
RUN apt-get update \
 && sed -e 's/#.*//' -e 's/[[:space:]]//g' /tmp/debian-packages.txt | grep -v '^$' \
    | xargs env DEBIAN_FRONTEND=noninteractive apt-get install -y -o APT::Install-Recommends=true \
 && rm -rf /var/lib/apt/lists/* /tmp/debian-packages.txt \
 && python3 -c "import dolfinx, dolfinx_mpc, adios4dolfinx, slepc4py, gmsh, pyvista, imageio, hypothesis"

# A non-root user whose home holds the caches. Runs usually pass --user "$(id -u):$(id -g)" so that
# the files written into the bind-mounted checkout belong to the caller: the home (and the cache
# volume, which Docker seeds from it) is writable by any user for that reason.
RUN useradd --create-home --uid 1000 --shell /bin/bash softshell \
 && mkdir -p /home/softshell/.cache /work \
 && chmod 1777 /home/softshell /home/softshell/.cache /work

ENV HOME=/home/softshell \
    XDG_CACHE_HOME=/home/softshell/.cache \
    OMP_NUM_THREADS=1 \
    OMPI_MCA_btl=self,sm \
    LANG=C.UTF-8 \
    PYTHONPATH=/work

USER softshell
WORKDIR /work
VOLUME ["/home/softshell/.cache"]
CMD ["make", "help"]
