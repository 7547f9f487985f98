<loop_functions library="build/source/CPFA/libCPFA_loop_functions" label="CPFA_loop_functions">
  <CPFA ProbabilityOfSwitchingToSearching="0.504" ProbabilityOfReturningToNest="0.001" UninformedSearchVariation="7.00154425649866" RateOfInformedSearchDecay="0.28" RateOfSiteFidelity="4.27" RateOfLayingPheromone="3.75" RateOfPheromoneDecay="0.03" PrintFinalScore="1"/>
  <settings MaxSimTimeInSeconds="600" MaxSimCounter="1" VariableFoodPlacement="0" OutputData="0"
            DrawDensityRate="4" DrawIDs="0" DrawTrails="0" DrawTargetRays="0"
            FoodDistribution="2" FoodItemCount="256" NumberOfClusters="4" ClusterWidthX="8" ClusterLengthY="8" PowerRank="4"
            FoodRadius="0.05" NestRadius="0.25" NestElevation="0.01"
            NestPosition_0="-3.75, -3.75"
            NestPosition_1="3.75, -3.75"
            NestPosition_2="-3.75, 3.75"
            NestPosition_3="3.75, 3.75"/>
</loop_functions>
