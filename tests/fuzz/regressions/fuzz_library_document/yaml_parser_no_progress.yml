# bblib bilrard ycoumen td(ocsame: topollgy_z
  , todoN5bblib8protocol12_GLOBAL__N_19ParseStopEasebases:
 eId:.5}
               type {fr dom