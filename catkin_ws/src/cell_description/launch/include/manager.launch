<launch>
  <!-- The one nodelet manager every nodelet of the cell joins. -->
  <arg name="manager" default="cell_manager" doc="its name"/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="4"/>
    <!-- Image-sized buffers (0.4-0.9 MB, a new message per output) would each be a fresh mmap
         and a page fault per 4 KB page on first touch; kept in the heap, they are reused. -->
    <env name="MALLOC_MMAP_THRESHOLD_" value="67108864"/>
    <env name="MALLOC_TRIM_THRESHOLD_" value="268435456"/>
  </node>
</launch>
